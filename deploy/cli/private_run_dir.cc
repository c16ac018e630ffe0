#include "deploy/cli/private_run_dir.h"

#include "common/config_node.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace hilnet {

namespace fs = std::filesystem;

std::string take_private_run_dir(const std::string& out) {
  auto refuse = [&](const std::string& why) { return ConfigError("--out " + out + ": " + why); };
  std::error_code ec;
  fs::create_directories(out, ec);  // new ones 0700: hilnet run's umask is 077
  if (ec) throw refuse("cannot make it (" + ec.message() + ")");
  const std::string path = fs::canonical(out, ec).string();
  if (ec) throw refuse(ec.message());
  // Checked by descriptor, not by path: what is checked is what is changed.
  const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) throw refuse(std::string("cannot open it as a directory (") + std::strerror(errno) + ")");
  struct stat st {};
  const bool stat_ok = ::fstat(fd, &st) == 0;
  std::string why;
  if (!stat_ok) {
    why = std::string("cannot stat it (") + std::strerror(errno) + ")";
  } else if (st.st_uid != ::geteuid()) {
    why = "owned by uid " + std::to_string(st.st_uid) + ", not by this user (" + std::to_string(::geteuid()) +
          "): a run writes only into a directory of its own";
  } else if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0) {
    why = "writable by group or others (mode " + std::to_string((st.st_mode >> 6) & 7) + std::to_string((st.st_mode >> 3) & 7) +
          std::to_string(st.st_mode & 7) + "): anyone could plant or swap the run's files there; name a new directory";
  } else if ((st.st_mode & 077) != 0 && ::fchmod(fd, 0700) != 0) {
    why = std::string("cannot make it private (") + std::strerror(errno) + ")";
  }
  ::close(fd);
  if (!why.empty()) throw refuse(why);
  // What a directory holds from a time others could write it (a link to a
  // file of the user's, a file another user can read) survives its chmod:
  // every entry must be this user's own, and none a link.
  for (auto it = fs::recursive_directory_iterator(path, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    struct stat entry {};
    if (::lstat(it->path().c_str(), &entry) != 0) continue;  // gone meanwhile
    if (S_ISLNK(entry.st_mode)) throw refuse(it->path().string() + " is a symbolic link: a run follows none; name a new directory");
    if (entry.st_uid != ::geteuid()) {
      throw refuse(it->path().string() + " is owned by uid " + std::to_string(entry.st_uid) + ": name a new directory");
    }
  }
  if (ec) throw refuse("cannot read it (" + ec.message() + ")");
  return path;
}

}  // namespace hilnet
