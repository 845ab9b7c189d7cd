#include "output/output_file.hpp"

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <climits>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <fcntl.h>
#include <unistd.h>

#include "cmtm/core/error.hpp"
#include "cmtm/core/finite.hpp"
#include "output/csv.hpp"

namespace cmtm::cli {
namespace {

namespace fs = std::filesystem;

// Staged temporary files and created directories, for the SIGINT/SIGTERM handler. The handler may only use
// async-signal-safe calls (unlink, rmdir, raise) and may run while another thread registers or releases a name, so
// the names are copied into a fixed table of buffers (nothing is allocated or freed): a slot is claimed (free ->
// writing), filled, then published (-> file or directory); the handler reads published slots only. 512 slots of
// PATH_MAX bytes live in zero-initialized static storage: only the pages used are ever touched.
constexpr int kCleanupSlots = 512;
enum SlotState : int { kFree = 0, kWriting = 1, kFile = 2, kDirectory = 3 };
struct CleanupSlot {
  std::atomic<int> state{kFree};
  char path[PATH_MAX];
};
CleanupSlot cleanup_slots[kCleanupSlots];

extern "C" void removeStagedOnSignal(int sig) {
  for (CleanupSlot& s : cleanup_slots)
    if (s.state.load() == kFile) ::unlink(s.path);
  // Directories once they are empty; nested ones need as many passes as levels (slots are not in creation order).
  for (int pass = 0; pass < 8; ++pass)
    for (CleanupSlot& s : cleanup_slots)
      if (s.state.load() == kDirectory) ::rmdir(s.path);
  std::signal(sig, SIG_DFL);
  std::raise(sig);  // the default action: the shell sees "killed by SIGINT", not a normal exit
}

void installSignalCleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction previous {};
      sigaction(sig, nullptr, &previous);
      if (previous.sa_handler == SIG_IGN) continue;  // started under nohup: keep ignoring
      struct sigaction action {};
      action.sa_handler = removeStagedOnSignal;
      sigemptyset(&action.sa_mask);
      sigaction(sig, &action, nullptr);
    }
  });
}

// The slot holding `path`, or -1 when the table is full or the path too long (it is then removed by rollback only).
int registerCleanup(const std::string& path, bool directory) {
  installSignalCleanup();
  if (path.size() >= PATH_MAX) return -1;
  for (int k = 0; k < kCleanupSlots; ++k) {
    int expected = kFree;
    if (!cleanup_slots[k].state.compare_exchange_strong(expected, kWriting)) continue;
    std::memcpy(cleanup_slots[k].path, path.c_str(), path.size() + 1);
    cleanup_slots[k].state.store(directory ? kDirectory : kFile);
    return k;
  }
  return -1;
}

void releaseCleanup(int slot) {
  if (slot >= 0) cleanup_slots[slot].state.store(kFree);
}

// Throws when a CSV cell outside quotes is nan or inf: "FILE: line L, column C ('HEADER') is not finite".
void requireFiniteCsv(const std::string& path, const std::string& content) {
  std::vector<std::string> header;
  std::string cell;
  bool quoted = false, in_quotes = false;
  int line = 1, column = 0;
  const auto endCell = [&] {
    if (line == 1) header.push_back(cell);
    if (!quoted && readsAsNonFiniteNumber(cell)) {
      const std::string name = column < static_cast<int>(header.size()) ? " ('" + header[static_cast<size_t>(column)] + "')" : "";
      throw Error(path + ": line " + std::to_string(line) + ", column " + std::to_string(column + 1) + name + " is '" + cell +
                  "', not a finite number: nothing was written (an input too large for double precision?)");
    }
    cell.clear(), quoted = false, ++column;
  };
  for (size_t k = 0; k < content.size(); ++k) {
    const char c = content[k];
    if (in_quotes) {
      if (c == '"' && k + 1 < content.size() && content[k + 1] == '"') cell += c, ++k;
      else if (c == '"') in_quotes = false;
      else cell += c;
    } else if (c == '"') {
      in_quotes = quoted = true;
    } else if (c == ',') {
      endCell();
    } else if (c == '\n') {
      endCell();
      ++line, column = 0;
    } else if (c != '\r') {
      cell += c;
    }
  }
  if (!cell.empty()) endCell();
}

// Throws at the first non-finite number of `j`, naming its field ("summary.json: field 'errors[2].max' is inf").
void requireFiniteJson(const std::string& path, const nlohmann::json& j, const std::string& field) {
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (!std::isfinite(v))
      throw Error(path + ": field '" + field + "' is " + nonFiniteText(v) +
                  ", not a finite number: nothing was written (an input too large for double precision?)");
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) requireFiniteJson(path, it.value(), field.empty() ? it.key() : field + "." + it.key());
  } else if (j.is_array()) {
    for (size_t k = 0; k < j.size(); ++k) requireFiniteJson(path, j[k], field + "[" + std::to_string(k) + "]");
  }
}

// Opens a device or a pipe for writing without blocking: a FIFO that no process reads blocks open(2) forever
// (`validate --csv FIFO`); O_NONBLOCK makes that ENXIO, reported by name. The descriptor is then made blocking
// again, so that a slow reader is waited for, not an error.
int openInPlace(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENXIO) throw Error(path + ": a named pipe (FIFO) that no process reads; start its reader first");
    throw Error(path + ": cannot open for writing (" + std::strerror(errno) + ")");
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  return fd;
}

void writeInPlace(const std::string& path, const std::string& content) {
  const int fd = openInPlace(path);
  for (size_t done = 0; done < content.size();) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = errno;
      ::close(fd);
      throw Error(path + ": write failed (" + std::strerror(e) + ")");
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) throw Error(path + ": write failed (" + std::strerror(errno) + ")");
}

// Two outputs of one command naming one file: the second would silently replace the first (`validate --json F
// --csv F`). Compared as absolute, normalized paths (a.json and ./a.json are one file); standard output may repeat.
// `earlier` holds the outputs seen so far.
void requireDistinctOutput(const std::string& path, const std::vector<std::string>& earlier) {
  if (path == "-") return;
  const fs::path target = fs::absolute(path).lexically_normal();
  for (const std::string& other : earlier)
    if (other != "-" && fs::absolute(other).lexically_normal() == target)
      throw Error(path + ": named by two outputs of this command (" + other + " and " + path + ")");
}

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

void writeStream(std::ostream& out, const std::string& path, const std::string& content) {
  out << content;
  out.flush();
  if (!out) throw Error(path + ": write failed");
}

}  // namespace

OutputBatch::~OutputBatch() {
  if (!committed_) rollback();
}

void OutputBatch::add(const std::string& path, const nlohmann::json& content, int indent) {
  requireFiniteJson(path == "-" ? "standard output" : path, content, "");
  add(path, content.dump(indent) + "\n");
}

void OutputBatch::add(const std::string& path, const std::string& content) {
  if (committed_) throw Error(path + ": output batch already committed");
  if (endsWith(path, ".csv")) requireFiniteCsv(path, content);
  std::vector<std::string> earlier;
  for (const Staged& s : staged_) earlier.push_back(s.path);
  requireDistinctOutput(path, earlier);
  if (path == "-") {
    staged_.push_back({path, "", content, -1});
    return;
  }
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!ec && fs::exists(status) && !fs::is_regular_file(status)) {
    // A device or a pipe: renaming a temporary file over it would replace the device (it once replaced /dev/full).
    if (fs::is_directory(status)) throw Error(path + ": is a directory");
    staged_.push_back({path, "", content, -1});
    return;
  }
  // Missing parent directories are created, from the outermost, and removed again on rollback.
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::exists(parent, ec)) {
    std::vector<fs::path> missing;
    for (fs::path p = parent; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) missing.push_back(p);
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
      if (!fs::create_directory(*it, ec) || ec) throw Error(it->string() + ": cannot create output directory");
      created_dirs_.push_back({it->string(), registerCleanup(it->string(), true)});
    }
  }
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(staged_.size());
  staged_.push_back({path, tmp, "", registerCleanup(tmp, false)});
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path + ": cannot open for writing");
  writeStream(out, path, content);
}

void OutputBatch::commit() {
  if (committed_) return;
  // Standard output and devices first: if they fail, no regular file has been moved into place yet.
  for (const Staged& s : staged_) {
    if (!s.tmp.empty()) continue;
    if (s.path == "-") {
      writeStream(std::cout, "standard output", s.content);
    } else {
      writeInPlace(s.path, s.content);
    }
  }
  for (size_t k = 0; k < staged_.size(); ++k) {
    const Staged& s = staged_[k];
    if (s.tmp.empty()) continue;
    if (std::rename(s.tmp.c_str(), s.path.c_str()) != 0) throw Error(s.path + ": cannot move the finished file into place");
    releaseCleanup(s.cleanup_slot);
  }
  committed_ = true;
  for (const CreatedDirectory& d : created_dirs_) releaseCleanup(d.cleanup_slot);
}

void OutputBatch::rollback() noexcept {
  for (const Staged& s : staged_)
    if (!s.tmp.empty()) {
      std::remove(s.tmp.c_str());
      releaseCleanup(s.cleanup_slot);
    }
  std::error_code ec;
  for (auto it = created_dirs_.rbegin(); it != created_dirs_.rend(); ++it) {
    fs::remove(it->path, ec);  // only if empty
    releaseCleanup(it->cleanup_slot);
  }
}

void writeOutput(const std::string& path, const std::string& content) {
  OutputBatch batch;
  batch.add(path, content);
  batch.commit();
}

void writeOutput(const std::string& path, const nlohmann::json& content, int indent) {
  OutputBatch batch;
  batch.add(path, content, indent);
  batch.commit();
}

void checkOutputsBeforeWork(const PlannedOutputs& outputs) {
  std::vector<std::string> seen;
  const auto check = [&](const std::string& path, bool directory) {
    if (path == "-") return;
    if (path.empty()) throw Error("an output path is empty");
    requireDistinctOutput(path, seen);
    seen.push_back(path);
    const fs::path target = fs::absolute(path).lexically_normal();
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (fs::exists(status)) {
      if (directory && !fs::is_directory(status)) throw Error(path + ": exists and is not a directory (an output directory)");
      if (!directory && fs::is_directory(status)) throw Error(path + ": is a directory (an output file)");
      if (directory ? ::access(path.c_str(), W_OK | X_OK) != 0 : (fs::is_regular_file(status) && ::access(path.c_str(), W_OK) != 0))
        throw Error(path + ": not writable");
      return;
    }
    fs::path ancestor = target.parent_path();
    while (!ancestor.empty() && !fs::exists(ancestor, ec) && ancestor != ancestor.root_path()) ancestor = ancestor.parent_path();
    if (!fs::is_directory(ancestor, ec)) throw Error(path + ": cannot create it under " + ancestor.string() + ", which is not a directory");
    if (::access(ancestor.c_str(), W_OK | X_OK) != 0) throw Error(path + ": cannot create it: " + ancestor.string() + " is not writable");
  };
  for (const std::string& f : outputs.files) check(f, false);
  for (const std::string& d : outputs.directories) check(d, true);
}

void ensureDirectory(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw Error(dir + ": cannot create output directory");
}

}  // namespace cmtm::cli
