#include "output/output_file.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <unistd.h>

#include "cmtm/core/error.hpp"

namespace cmtm::cli {
namespace {

namespace fs = std::filesystem;

void writeStream(std::ostream& out, const std::string& path, const std::string& content) {
  out << content;
  out.flush();
  if (!out) throw Error(path + ": write failed");
}

}  // namespace

OutputBatch::~OutputBatch() {
  if (!committed_) rollback();
}

void OutputBatch::add(const std::string& path, const std::string& content) {
  if (committed_) throw Error(path + ": output batch already committed");
  // Two outputs of one command naming the same file: the second would silently replace the first (`validate --json F
  // --csv F`). Compared as absolute, normalized paths (a.json and ./a.json are one file); standard output may repeat.
  if (path != "-") {
    const fs::path target = fs::absolute(path).lexically_normal();
    for (const Staged& s : staged_)
      if (s.path != "-" && fs::absolute(s.path).lexically_normal() == target)
        throw Error(path + ": named by two outputs of this command (" + s.path + " and " + path + ")");
  }
  if (path == "-") {
    staged_.push_back({path, "", content});
    return;
  }
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!ec && fs::exists(status) && !fs::is_regular_file(status)) {
    // A device or a pipe: renaming a temporary file over it would replace the device (it once replaced /dev/full).
    if (fs::is_directory(status)) throw Error(path + ": is a directory");
    staged_.push_back({path, "", content});
    return;
  }
  // Missing parent directories are created, from the outermost, and removed again on rollback.
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::exists(parent, ec)) {
    std::vector<fs::path> missing;
    for (fs::path p = parent; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) missing.push_back(p);
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
      if (!fs::create_directory(*it, ec) || ec) throw Error(it->string() + ": cannot create output directory");
      created_dirs_.push_back(it->string());
    }
  }
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(staged_.size());
  staged_.push_back({path, tmp, ""});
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
      std::ofstream out(s.path, std::ios::binary);
      if (!out) throw Error(s.path + ": cannot open for writing");
      writeStream(out, s.path, s.content);
    }
  }
  for (size_t k = 0; k < staged_.size(); ++k) {
    const Staged& s = staged_[k];
    if (s.tmp.empty()) continue;
    if (std::rename(s.tmp.c_str(), s.path.c_str()) != 0) throw Error(s.path + ": cannot move the finished file into place");
  }
  committed_ = true;
}

void OutputBatch::rollback() noexcept {
  for (const Staged& s : staged_)
    if (!s.tmp.empty()) std::remove(s.tmp.c_str());
  std::error_code ec;
  for (auto it = created_dirs_.rbegin(); it != created_dirs_.rend(); ++it) fs::remove(*it, ec);  // only if empty
}

void writeOutput(const std::string& path, const std::string& content) {
  OutputBatch batch;
  batch.add(path, content);
  batch.commit();
}

void ensureDirectory(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw Error(dir + ": cannot create output directory");
}

}  // namespace cmtm::cli
