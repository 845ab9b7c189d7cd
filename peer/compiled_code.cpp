#include "compiled_code.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"

namespace cmtm::peer {
namespace fs = std::filesystem;

namespace {

std::string envOr(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

// FNV-1a of the key: names the cache entry only; the entry is used when its stored key matches byte for byte.
std::string keyHash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const char c : text) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return fmt::format("{:016x}", h);
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  if (!out) throw Error("codegen: cannot write " + p.string());
}

std::vector<std::string> splitFlags(const std::string& flags) {
  std::vector<std::string> out;
  std::istringstream ss(flags);
  for (std::string f; ss >> f;) out.push_back(f);
  return out;
}

struct CompilerRun {
  bool exceeded = false;
  int status = 0;  // exit status when it finished
  std::string output;
  double seconds = 0;
};

// Runs `argv` with stdout and stderr into `log`, killed (with its process group) when it overruns `budget_s`.
// cmtm::Error when the program cannot be started (the message names it).
CompilerRun runWithBudget(const std::vector<std::string>& argv, const fs::path& log, double budget_s) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int report[2];  // the child writes errno here if exec fails; closed on a successful exec
  if (pipe2(report, O_CLOEXEC) != 0) throw Error(std::string("codegen: pipe: ") + std::strerror(errno));
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) throw Error(std::string("codegen: fork: ") + std::strerror(errno));
  if (pid == 0) {
    setpgid(0, 0);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    execvp(args[0], args.data());
    const int e = errno;
    (void)!write(report[1], &e, sizeof e);
    _exit(127);
  }
  close(report[1]);
  int exec_errno = 0;
  const bool exec_failed = read(report[0], &exec_errno, sizeof exec_errno) == static_cast<ssize_t>(sizeof exec_errno);
  close(report[0]);
  CompilerRun run;
  int status = 0;
  for (;;) {
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) throw Error(std::string("codegen: waitpid: ") + std::strerror(errno));
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > budget_s) {
      kill(-pid, SIGKILL);
      kill(pid, SIGKILL);
      while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      run.exceeded = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (exec_failed)
    throw Error("codegen: cannot run the compiler '" + argv[0] + "': " + std::strerror(exec_errno) +
                " (install it, or name another with CMTM_CODEGEN_CC)");
  run.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  run.output = readText(log);
  if (run.output.size() > 2000) run.output = "..." + run.output.substr(run.output.size() - 2000);
  return run;
}

}  // namespace

CompileSettings compileSettings() {
  CompileSettings s;
#ifdef CMTM_CODEGEN_DEFAULT_CC
  s.compiler = CMTM_CODEGEN_DEFAULT_CC;
  s.flags = CMTM_CODEGEN_DEFAULT_FLAGS;
  s.cache_dir = CMTM_CODEGEN_DEFAULT_CACHE;
#else
  s.compiler = "cc";
  s.flags = "-O3 -DNDEBUG";
  s.cache_dir = (fs::temp_directory_path() / "cmtm-codegen").string();
#endif
  s.compiler = envOr("CMTM_CODEGEN_CC", s.compiler);
  s.flags = envOr("CMTM_CODEGEN_FLAGS", s.flags);
  s.cache_dir = envOr("CMTM_CODEGEN_CACHE", s.cache_dir);
  const auto positive = [](const char* name, double max, double& value) {
    const std::string text = envOr(name, "");
    if (text.empty()) return;
    const std::optional<double> v = parseDouble(text);
    if (!v || !(*v > 0) || *v > max) throw Error(fmt::format("{}: '{}' is not a number in (0, {}]", name, text, max));
    value = *v;
  };
  positive("CMTM_CODEGEN_BUDGET", 86400, s.budget_s);
  positive("CMTM_CODEGEN_MAX_MB", 1e4, s.max_code_mb);
  return s;
}

SharedLibrary::SharedLibrary(const std::string& path) : path_(path) {
  handle_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle_) {
    const char* why = dlerror();
    throw Error("codegen: cannot load " + path + ": " + (why ? why : "unknown reason"));
  }
}

SharedLibrary::~SharedLibrary() {
  if (handle_) dlclose(handle_);
}

void* SharedLibrary::symbol(const std::string& name) const {
  dlerror();
  void* p = dlsym(handle_, name.c_str());
  if (!p) throw Error("codegen: " + path_ + " has no symbol '" + name + "'");
  return p;
}

CompiledCode compileCached(const std::string& key_text, const std::function<void(const std::string&)>& generate,
                           const CompileSettings& settings) {
  const std::string key = key_text + "\ncompiler: " + settings.compiler + " " + settings.flags +
                          fmt::format("\nbudget_s: {}\nmax_code_mb: {}\n", settings.budget_s, settings.max_code_mb);
  std::error_code ec;
  fs::create_directories(settings.cache_dir, ec);
  if (ec) throw Error("codegen: cannot create the cache directory " + settings.cache_dir + ": " + ec.message());
  const fs::path entry = fs::path(settings.cache_dir) / keyHash(key);
  CompiledCode out;
  out.directory = entry.string();
  const auto fromEntry = [&](const fs::path& dir, bool cached) {
    const nlohmann::json info = nlohmann::json::parse(readText(dir / "info.json"));
    out.generate_s = info.at("generate_s").get<double>();
    out.compile_s = info.at("compile_s").get<double>();
    out.code_bytes = info.at("code_bytes").get<long long>();
    out.refusal = info.value("refusal", "");
    out.cached = cached;
    if (out.refusal.empty()) out.library = std::make_shared<SharedLibrary>((dir / "code.so").string());
    return out;
  };
  if (fs::exists(entry / "info.json") && readText(entry / "key.txt") == key) return fromEntry(entry, true);

  // Build in a private directory, then publish it with one rename: a concurrent run (ctest -j) of the same model
  // either wins the rename or finds the entry complete; nobody loads a half-written library.
  std::string tmpl = (fs::path(settings.cache_dir) / ".build-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) throw Error("codegen: cannot create a directory in " + settings.cache_dir);
  const fs::path tmp = tmpl;
  const fs::path c_file = tmp / "code.c";
  const auto t0 = std::chrono::steady_clock::now();
  try {
    generate(c_file.string());
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  nlohmann::json info;
  info["generate_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  info["code_bytes"] = static_cast<long long>(fs::file_size(c_file));
  std::vector<std::string> argv = {settings.compiler};
  for (const std::string& f : splitFlags(settings.flags)) argv.push_back(f);
  argv.insert(argv.end(), {"-fPIC", "-shared", c_file.string(), "-o", (tmp / "code.so").string(), "-lm"});
  CompilerRun run;
  const double mb = info["code_bytes"].get<long long>() / 1e6;
  if (mb > settings.max_code_mb) {
    run.exceeded = true;  // refused without compiling: remembered like an overrun
    info["compile_s"] = 0.0;
    info["refusal"] = fmt::format("the generated code ({:.1f} MB of C) is over the {:g} MB cap of what compiles within "
                                  "the budget",
                                  mb, settings.max_code_mb);
  } else {
    try {
      run = runWithBudget(argv, tmp / "compiler.log", settings.budget_s);
    } catch (...) {
      fs::remove_all(tmp, ec);
      throw;
    }
    info["compile_s"] = run.seconds;
  }
  if (!info.contains("refusal") && run.exceeded)
    info["refusal"] = fmt::format("compiling the generated code ({:.1f} MB of C) exceeded the {:g} s budget", mb,
                                  settings.budget_s);
  else if (!info.contains("refusal") && run.status != 0)
    info["refusal"] = fmt::format("the compiler '{}' failed (exit {}): {}", settings.compiler, run.status, run.output);
  fs::remove(c_file, ec);  // the C file is large and can be generated again; the library and the key are kept
  writeText(tmp / "key.txt", key);
  writeText(tmp / "info.json", info.dump(1));
  // A failed compilation is not published: it may be this machine's problem (disk, memory), not the model's.
  if (run.status != 0 && !run.exceeded) {
    fromEntry(tmp, false);
    fs::remove_all(tmp, ec);
    return out;
  }
  fs::rename(tmp, entry, ec);
  if (!ec) return fromEntry(entry, false);
  // Another run published the entry first (or an entry of another key sits there): load ours, then drop it (the
  // loaded library stays mapped after its file is removed).
  CompiledCode mine = fromEntry(tmp, false);
  fs::remove_all(tmp, ec);
  return mine;
}

}  // namespace cmtm::peer
