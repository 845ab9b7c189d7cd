#include "cmtm/io/input_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cmtm/core/error.hpp"

namespace cmtm {
namespace {

// Standard input is consumed by its first reader; a second "-" would silently read nothing.
std::atomic<bool> standard_input_read{false};

// Closes the descriptor on every exit path (errors are thrown from between open and read).
struct Descriptor {
  int fd = -1;
  bool owned = true;
  ~Descriptor() {
    if (fd >= 0 && owned) ::close(fd);
  }
};

// An anonymous pipe (process substitution, a shell pipeline) has a writer for as long as it exists; a named FIFO
// may have none, and reading it would block forever. Linux names the former "pipe:[inode]" under /proc/self/fd.
bool isAnonymousPipe(int fd) {
  char target[64] = {};
  const std::string link = "/proc/self/fd/" + std::to_string(fd);
  const ssize_t n = ::readlink(link.c_str(), target, sizeof target - 1);
  return n > 5 && std::strncmp(target, "pipe:", 5) == 0;
}

std::string kindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a named pipe (FIFO), which blocks until a writer opens it";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

std::string readInputFile(const std::string& path, const std::string& what) {
  const std::string expected = "expected a " + what + " file";
  Descriptor d;
  const std::string name = path == "-" ? std::string("standard input") : path;
  if (path == "-") {
    if (standard_input_read.exchange(true)) throw Error("-: standard input is already read by another input of this command");
    d.fd = STDIN_FILENO;
    d.owned = false;
  } else {
    // O_NONBLOCK: opening a FIFO without a writer returns at once instead of blocking; it is refused below.
    d.fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (d.fd < 0) {
      throw Error(path + ": cannot open " + what + " file (" + std::strerror(errno) + ")");
    }
  }
  struct stat st {};
  if (::fstat(d.fd, &st) != 0) throw Error(name + ": cannot read " + what + " file (" + std::strerror(errno) + ")");
  const bool pipe = S_ISFIFO(st.st_mode) && isAnonymousPipe(d.fd);
  if (!S_ISREG(st.st_mode) && !pipe)
    throw Error(name + ": is " + kindOf(st.st_mode) + ", " + expected +
                (S_ISDIR(st.st_mode) ? "" : " (a regular file, a pipe, or '-' for standard input)"));
  if (S_ISREG(st.st_mode) && static_cast<unsigned long long>(st.st_size) > kMaxInputFileBytes)
    throw Error(name + ": " + std::to_string(st.st_size) + " bytes, over the " + std::to_string(kMaxInputFileBytes >> 20) +
                " MiB bound of a " + what + " file");
  // Back to blocking reads: a pipe's writer may still be producing the text.
  const int flags = ::fcntl(d.fd, F_GETFL);
  if (flags >= 0 && (flags & O_NONBLOCK)) ::fcntl(d.fd, F_SETFL, flags & ~O_NONBLOCK);
  std::string text;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(d.fd, buffer, sizeof buffer);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error(name + ": cannot read " + what + " file (" + std::strerror(errno) + ")");
    }
    // A pipe's size is unknown before reading, and a regular file may grow while it is read: bounded here too.
    if (text.size() + static_cast<std::size_t>(n) > kMaxInputFileBytes)
      throw Error(name + ": over the " + std::to_string(kMaxInputFileBytes >> 20) + " MiB bound of a " + what + " file");
    text.append(buffer, static_cast<std::size_t>(n));
  }
  return text;
}

}  // namespace cmtm
