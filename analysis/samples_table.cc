#include "analysis/samples_table.h"

#include <matio.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hilnet {

int SamplesTable::index(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

const SampleColumn& SamplesTable::column(const std::string& name) const {
  const int i = index(name);
  if (i < 0) throw std::runtime_error("samples.csv has no column '" + name + "'");
  return columns[static_cast<std::size_t>(i)];
}

SamplesTable read_samples_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  SamplesTable t;
  std::string line, cell;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty file");
  std::stringstream header(line);
  while (std::getline(header, cell, ',')) t.names.push_back(cell);
  t.columns.resize(t.names.size());
  while (std::getline(in, line)) {
    std::size_t col = 0, start = 0;
    while (col < t.names.size()) {
      const std::size_t comma = line.find(',', start);
      const std::string v = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      t.columns[col].push_back(v.empty() ? std::nan("") : std::strtod(v.c_str(), nullptr));
      ++col;
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    for (; col < t.names.size(); ++col) t.columns[col].push_back(std::nan(""));
  }
  return t;
}

void write_samples_mat(const SamplesTable& t, const std::string& path) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  if (mat == nullptr) throw std::runtime_error("cannot create " + path);
  for (std::size_t i = 0; i < t.names.size(); ++i) {
    size_t dims[2] = {t.columns[i].size(), 1};
    matvar_t* var = Mat_VarCreate(t.names[i].c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                                  const_cast<double*>(t.columns[i].data()), MAT_F_DONT_COPY_DATA);
    if (var == nullptr || Mat_VarWrite(mat, var, MAT_COMPRESSION_ZLIB) != 0) {
      if (var != nullptr) Mat_VarFree(var);
      Mat_Close(mat);
      throw std::runtime_error("cannot write variable " + t.names[i] + " to " + path);
    }
    Mat_VarFree(var);
  }
  Mat_Close(mat);
}

}  // namespace hilnet
