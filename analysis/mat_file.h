// A MATLAB 5 file being written (libmatio), closed when this goes. Not
// real-time safe; every write throws std::runtime_error naming the variable.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

struct _mat_t;  // libmatio's file handle

namespace hilnet {

class MatFile {
 public:
  enum class Compression { kNone, kZlib };
  MatFile(const std::string& path, Compression compression);
  ~MatFile();
  MatFile(const MatFile&) = delete;
  MatFile& operator=(const MatFile&) = delete;

  // A rows x cols matrix, column-major (MATLAB's order, and Eigen's default).
  void write_doubles(const std::string& name, const double* data, std::size_t rows, std::size_t cols);
  // A column cell array of char rows ({'a'; 'bc'} in MATLAB).
  void write_strings(const std::string& name, const std::vector<std::string>& values);

 private:
  std::string path_;
  _mat_t* mat_;
  Compression compression_;
};

}  // namespace hilnet
