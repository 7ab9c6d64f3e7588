#include "rapidadapt/common/input_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

namespace rapidadapt {
namespace {

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string not_regular(mode_t mode) { return "is " + kind_of(mode) + ", not a regular file"; }

std::string folder_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

int json_nesting_depth(std::string_view text) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > deepest) deepest = depth;
      if (deepest > kMaxJsonDepth) return deepest;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

std::string json_depth_problem(std::string_view text) {
  if (json_nesting_depth(text) <= kMaxJsonDepth) return "";
  return "the JSON nests arrays/objects deeper than " + std::to_string(kMaxJsonDepth) + " levels (the limit)";
}

std::string path_text_problem(const std::string& path) {
  if (path.empty()) return "the path is empty";
  if (path.find('\0') != std::string::npos) return "the path contains a NUL byte";
  return "";
}

bool is_regular_file(const std::string& path) {
  struct stat st {};
  return path_text_problem(path).empty() && ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

InputFile read_input_file(const std::string& path, std::size_t max_bytes) {
  InputFile out;
  if (const std::string p = path_text_problem(path); !p.empty()) {
    out.error = p;
    return out;
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    out.missing = errno == ENOENT;
    out.error = std::strerror(errno);
    return out;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    out.error = std::strerror(errno);
  } else if (!S_ISREG(st.st_mode)) {
    out.error = not_regular(st.st_mode);
  } else if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    out.error = "is " + std::to_string(static_cast<long long>(st.st_size)) + " bytes, more than the " +
                std::to_string(max_bytes) + " allowed";
  } else {
    out.text.resize(static_cast<std::size_t>(st.st_size));
    std::size_t got = 0;
    for (;;) {
      if (got == out.text.size()) {
        if (out.text.size() >= max_bytes + 1) break;
        out.text.resize(std::min(max_bytes + 1, out.text.size() * 2 + 4096));  // a file that grew meanwhile
      }
      const ssize_t n = ::read(fd, &out.text[got], out.text.size() - got);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        out.error = std::strerror(errno);
        break;
      }
      if (n == 0) break;
      got += static_cast<std::size_t>(n);
    }
    out.text.resize(got);
    if (out.error.empty() && got > max_bytes) out.error = "is more than the " + std::to_string(max_bytes) + " bytes allowed";
  }
  ::close(fd);
  if (!out.error.empty()) out.text.clear();
  return out;
}

std::string output_path_problem(const std::string& path) {
  if (const std::string p = path_text_problem(path); !p.empty()) return p;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) return not_regular(st.st_mode);
    if (::access(path.c_str(), W_OK) != 0) return "cannot be written (" + std::string(std::strerror(errno)) + ")";
    return "";
  }
  if (errno != ENOENT) return std::strerror(errno);
  if (base_of(path).empty()) return "names a folder, not a file";
  const std::string folder = folder_of(path);
  struct stat dir {};
  if (::stat(folder.c_str(), &dir) != 0) return "the folder '" + folder + "' does not exist";
  if (!S_ISDIR(dir.st_mode)) return "'" + folder + "' is not a folder";
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    return "the folder '" + folder + "' cannot be written (" + std::string(std::strerror(errno)) + ")";
  }
  return "";
}

bool same_output_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  const bool ea = ::stat(a.c_str(), &sa) == 0, eb = ::stat(b.c_str(), &sb) == 0;
  if (ea && eb) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  if (ea != eb) return false;
  // Both new: the same name in the same folder.
  if (base_of(a) != base_of(b)) return false;
  struct stat fa {}, fb {};
  if (::stat(folder_of(a).c_str(), &fa) != 0 || ::stat(folder_of(b).c_str(), &fb) != 0) return folder_of(a) == folder_of(b);
  return fa.st_dev == fb.st_dev && fa.st_ino == fb.st_ino;
}

}  // namespace rapidadapt
