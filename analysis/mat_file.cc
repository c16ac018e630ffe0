#include "analysis/mat_file.h"

#include <matio.h>

#include <stdexcept>

namespace hilnet {

namespace {

// Frees a variable however its write ends.
struct OwnedVar {
  matvar_t* var;
  ~OwnedVar() {
    if (var != nullptr) Mat_VarFree(var);
  }
};

}  // namespace

MatFile::MatFile(const std::string& path, Compression compression)
    : path_(path), mat_(Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5)), compression_(compression) {
  if (mat_ == nullptr) throw std::runtime_error("cannot create " + path);
}

MatFile::~MatFile() { Mat_Close(mat_); }

void MatFile::write_doubles(const std::string& name, const double* data, std::size_t rows, std::size_t cols) {
  size_t dims[2] = {rows, cols};
  const OwnedVar v{Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(data),
                                 MAT_F_DONT_COPY_DATA)};
  const matio_compression how = compression_ == Compression::kZlib ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE;
  if (v.var == nullptr || Mat_VarWrite(mat_, v.var, how) != 0) throw std::runtime_error("cannot write variable " + name + " to " + path_);
}

void MatFile::write_strings(const std::string& name, const std::vector<std::string>& values) {
  size_t dims[2] = {values.size(), 1};
  const OwnedVar cell{Mat_VarCreate(name.c_str(), MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0)};
  if (cell.var == nullptr) throw std::runtime_error("cannot write variable " + name + " to " + path_);
  for (std::size_t i = 0; i < values.size(); ++i) {
    size_t sdims[2] = {1, values[i].size()};
    // Copied: the cell frees its elements with itself.
    matvar_t* s = Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UTF8, 2, sdims, const_cast<char*>(values[i].data()), 0);
    if (s == nullptr) throw std::runtime_error("cannot write variable " + name + " to " + path_);
    Mat_VarSetCell(cell.var, static_cast<int>(i), s);
  }
  if (Mat_VarWrite(mat_, cell.var, MAT_COMPRESSION_NONE) != 0) throw std::runtime_error("cannot write variable " + name + " to " + path_);
}

}  // namespace hilnet
