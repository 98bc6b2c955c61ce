// The pipeline runner (see runner.h).
#include "pipeline/runner.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "util/memory.h"
#include "util/sha256.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap {
namespace fs = std::filesystem;
using json = nlohmann::json;

fs::path PipelineStatePath(const fs::path& run_dir) { return run_dir / ".pipeline" / "state.json"; }

namespace {

std::string NowIso() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

int64_t MtimeTicks(const fs::path& p) {
  return static_cast<int64_t>(fs::last_write_time(p).time_since_epoch().count());
}

// One shell-safe word for the printed command lines.
std::string Quote(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return std::isalnum(c) || std::string_view("_./=:,+-@%").find(c) != std::string_view::npos;
  });
  if (plain) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string JoinArgv(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& a : argv) {
    if (!out.empty()) out += ' ';
    out += Quote(a);
  }
  return out;
}

struct StageState {
  std::string status;  // "ok", "running", "failed"
  std::string hash;
  double seconds = 0;
  std::string started, ended, error;
  double peak_rss_mb = 0;
};

struct RunState {
  std::string pipeline;  // name
  std::string file;
  std::map<std::string, StageState> stages;
};

json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path.string(), 0,
                     std::string("not a readable pipeline record (") + e.what() +
                         "); pass --force to start the run folder afresh");
  }
}

std::optional<RunState> ReadState(const fs::path& run_dir) {
  const fs::path path = PipelineStatePath(run_dir);
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  const json j = ReadJson(path);
  RunState s;
  try {
    s.pipeline = j.at("pipeline").get<std::string>();
    s.file = j.value("file", "");
    for (const auto& [name, st] : j.at("stages").items()) {
      StageState x;
      x.status = st.at("status").get<std::string>();
      x.hash = st.value("hash", "");
      x.seconds = st.value("seconds", 0.0);
      x.started = st.value("started", "");
      x.ended = st.value("ended", "");
      x.error = st.value("error", "");
      x.peak_rss_mb = st.value("peak_rss_mb", 0.0);
      s.stages[name] = x;
    }
  } catch (const json::exception& e) {
    throw InputError(path.string(), 0,
                     std::string("unexpected content (") + e.what() +
                         "); pass --force to start the run folder afresh");
  }
  return s;
}

void WriteState(const fs::path& run_dir, const RunState& s) {
  json j;
  j["pipeline"] = s.pipeline;
  j["file"] = s.file;
  j["stages"] = json::object();
  for (const auto& [name, st] : s.stages) {
    json x = {{"status", st.status}, {"hash", st.hash}, {"seconds", st.seconds},
              {"started", st.started}, {"ended", st.ended}};
    if (!st.error.empty()) x["error"] = st.error;
    if (st.peak_rss_mb > 0) x["peak_rss_mb"] = st.peak_rss_mb;
    j["stages"][name] = x;
  }
  WriteFileAtomic(PipelineStatePath(run_dir), j.dump(2) + "\n");
}

// Prints to the output stream and appends to RUN/pipeline.log.
class Log {
 public:
  Log(std::ostream& out, const fs::path& file) : out_(out), file_(file, std::ios::app) {}
  void Line(const std::string& s) {
    out_ << s << "\n";
    out_.flush();
    if (file_) {
      file_ << s << "\n";
      file_.flush();
    }
  }

 private:
  std::ostream& out_;
  std::ofstream file_;
};

std::string Seconds(double s) {
  std::ostringstream ss;
  ss << std::fixed << std::setprecision(1) << s;
  return ss.str();
}

}  // namespace

InputFingerprint FingerprintInput(const fs::path& path) {
  InputFingerprint f;
  std::error_code ec;
  Sha256 h;
  try {
    if (fs::is_directory(path, ec)) {
      std::vector<std::string> lines;
      for (auto it = fs::recursive_directory_iterator(path); it != fs::recursive_directory_iterator();
           ++it) {
        const fs::path rel = it->path().lexically_relative(path);
        if (it->is_directory()) {
          lines.push_back("d " + rel.generic_string());
          continue;
        }
        const uint64_t size = it->is_regular_file() ? it->file_size() : 0;
        lines.push_back("f " + rel.generic_string() + " " + std::to_string(size) + " " +
                        std::to_string(MtimeTicks(it->path())));
        ++f.files;
        f.bytes += size;
      }
      std::sort(lines.begin(), lines.end());
      h.Update("folder\n" + path.string() + "\n");
      for (const std::string& l : lines) h.Update(l + "\n");
    } else {
      f.files = 1;
      f.bytes = fs::file_size(path);
      h.Update("file\n" + path.string() + "\n" + std::to_string(f.bytes) + " " +
               std::to_string(MtimeTicks(path)) + "\n");
    }
  } catch (const fs::filesystem_error& e) {
    throw RuntimeError("cannot read input " + path.string() + ": " + e.what());
  }
  f.sha256 = h.HexDigest();
  return f;
}

std::string FormatTimingTable(const PipelineRunResult& r) {
  size_t wn = 5, wc = 7;
  for (const StageOutcome& s : r.stages) {
    wn = std::max(wn, s.name.size());
    wc = std::max(wc, s.command.size());
  }
  auto pad = [](std::string s, size_t w) {
    s.resize(std::max(s.size(), w), ' ');
    return s;
  };
  std::ostringstream ss;
  ss << pad("stage", wn) << "  " << pad("command", wc) << "  " << pad("status", 8) << "  seconds  peak MiB\n";
  for (const StageOutcome& s : r.stages) {
    const bool ran = s.status == "ran" || s.status == "failed";
    const std::string secs = ran ? Seconds(s.seconds) : "-";
    const std::string mib = ran ? std::to_string(static_cast<long long>(s.peak_rss_mb + 0.5)) : "-";
    ss << pad(s.name, wn) << "  " << pad(s.command, wc) << "  " << pad(s.status, 8) << "  "
       << std::setw(7) << secs << "  " << std::setw(8) << mib << "\n";
  }
  ss << pad("total", wn) << "  " << pad("", wc) << "  " << pad("", 8) << "  " << std::setw(7)
     << Seconds(r.seconds) << "\n";
  return ss.str();
}

namespace {

class Runner {
 public:
  Runner(const ResolvedPipeline& p, const PipelineRunOptions& o, const StageRunner& run)
      : p_(p), o_(o), run_(run), out_(o.out ? *o.out : std::cout) {}

  PipelineRunResult Run() {
    CheckSelection();
    CheckRunFolder();
    ComputeHashes();
    // Everything is checked: from here on the run folder is written.
    start_iso_ = NowIso();
    const auto t0 = std::chrono::steady_clock::now();
    fs::create_directories(p_.run_dir / ".pipeline");
    state_.pipeline = p_.name;
    state_.file = p_.file.string();
    for (auto it = state_.stages.begin(); it != state_.stages.end();)  // stages no longer in the file
      it = p_.Find(it->first) ? std::next(it) : state_.stages.erase(it);
    WriteState(p_.run_dir, state_);
    log_.emplace(out_, p_.run_dir / "pipeline.log");

    const size_t n = p_.stages.size();
    result_.stages.resize(n);
    for (size_t i = 0; i < n; ++i)
      result_.stages[i] = {p_.stages[i].name, p_.stages[i].command, "not run", hashes_[i], 0, 0, ""};
    log_->Line("== " + start_iso_ + " inspectmap run " + p_.file.string() + " -> " +
               p_.run_dir.string() + (o_.force ? " (--force)" : "") +
               (o_.from.empty() ? "" : " (--from " + o_.from + ")") +
               (o_.only.empty() ? "" : " (--only " + o_.only + ")"));
    WriteManifest("running");

    for (size_t i = 0; i < n; ++i) {
      const ResolvedStage& s = p_.stages[i];
      StageOutcome& outcome = result_.stages[i];
      const std::string tag = "[" + std::to_string(i + 1) + "/" + std::to_string(n) + "] " + s.name;
      if (!selected_[i]) {
        log_->Line(tag + ": not run (" + (o_.only.empty() ? "--from " + o_.from : "--only " + o_.only) +
                   ")");
        continue;
      }
      if (!o_.force && o_.from.empty() && o_.only.empty() && Unchanged(i)) {
        outcome.status = "skipped";
        log_->Line(tag + ": skipped (unchanged)");
        continue;
      }
      if (!RunStage(i, tag)) break;
    }
    result_.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    WriteManifest(result_.exit_code == 0 ? "ok" : "failed");
    std::istringstream table(FormatTimingTable(result_));
    for (std::string line; std::getline(table, line);) log_->Line(line);
    int ran = 0, skipped = 0;
    for (const StageOutcome& s : result_.stages) {
      ran += s.status == "ran";
      skipped += s.status == "skipped";
    }
    if (result_.exit_code == 0) {
      log_->Line("done in " + Seconds(result_.seconds) + " s: " + std::to_string(ran) + " ran, " +
                 std::to_string(skipped) + " skipped; results in " + p_.run_dir.string());
    } else {
      log_->Line("pipeline stopped: " + result_.error + "; the earlier stages' results are kept in " +
                 p_.run_dir.string() + " (a re-run skips them)");
    }
    return result_;
  }

 private:
  void CheckSelection() {
    if (!o_.from.empty() && !o_.only.empty()) throw UsageError("--from and --only exclude each other");
    auto check = [&](const std::string& name, const char* flag) {
      if (!name.empty() && p_.Index(name) < 0) {
        std::string names;
        for (const ResolvedStage& s : p_.stages) names += (names.empty() ? "" : ", ") + s.name;
        throw UsageError(std::string(flag) + " " + name + ": no such stage in " + p_.file.string() +
                         " (stages: " + names + ")");
      }
    };
    check(o_.from, "--from");
    check(o_.only, "--only");
    selected_.assign(p_.stages.size(), true);
    if (!o_.from.empty())
      for (int i = 0; i < p_.Index(o_.from); ++i) selected_[i] = false;
    if (!o_.only.empty())
      for (size_t i = 0; i < p_.stages.size(); ++i) selected_[i] = p_.stages[i].name == o_.only;
  }

  void CheckRunFolder() {
    const fs::path& run = p_.run_dir;
    std::error_code ec;
    if (!fs::exists(run, ec)) return;
    if (!fs::is_directory(run, ec))
      throw InputError(run.string(), 0, "run folder path exists and is not a folder");
    if (fs::is_empty(run, ec)) return;
    if (o_.force) {
      // Whatever RUN holds (even unreadable records) is replaced stage by stage; this
      // pipeline's own state still gives --from/--only the earlier stages' hashes.
      try {
        if (std::optional<RunState> state = ReadState(run); state && state->pipeline == p_.name)
          state_ = *state;
      } catch (const InputError&) {
      }
      return;
    }
    std::optional<RunState> state = ReadState(run);
    std::string owner = state ? state->pipeline : "";
    const fs::path manifest = run / "manifest.json";
    if (owner.empty() && fs::exists(manifest, ec)) {
      const json j = ReadJson(manifest);
      if (j.contains("pipeline") && j["pipeline"].is_object())
        owner = j["pipeline"].value("name", "");
    }
    if (owner.empty())
      throw InputError(run.string(), 0,
                       "run folder exists, is not empty and holds no pipeline run (no "
                       "manifest.json); pass --force to run into it anyway, or choose another --out");
    if (owner != p_.name)
      throw InputError(manifest.string(), 0,
                       "run folder holds the results of pipeline '" + owner + "', not '" + p_.name +
                           "'; pass --force to replace them, or choose another --out");
    if (state) state_ = *state;
  }

  // Config hashes of all stages, before anything runs. A stage that will not run uses
  // its recorded hash; a selected stage needing a stage without a successful run is an
  // error.
  void ComputeHashes() {
    std::map<std::string, InputFingerprint> fingerprints;
    hashes_.assign(p_.stages.size(), "");
    std::error_code ec;
    for (size_t i = 0; i < p_.stages.size(); ++i) {
      const ResolvedStage& s = p_.stages[i];
      if (!selected_[i]) {
        auto it = state_.stages.find(s.name);
        if (it != state_.stages.end() && it->second.status == "ok" && fs::is_directory(s.out_dir, ec))
          hashes_[i] = it->second.hash;
        continue;
      }
      Sha256 h;
      h.Update("inspectmap pipeline stage v1\ncommand " + s.command + "\n");
      for (const std::string& a : s.argv) h.Update("arg " + a + "\n");
      for (const ResolvedInput& in : s.inputs) {
        if (!in.stage.empty()) {
          const int j = p_.Index(in.stage);
          if (hashes_[j].empty())
            throw InputError(p_.file.string(), 0,
                             "stage '" + s.name + "' needs stage '" + in.stage +
                                 "', which is not selected and has no successful run in " +
                                 p_.run_dir.string() + " (run without --from/--only first)");
          h.Update("input stage " + in.stage + " " + hashes_[j] + "\n");
        } else {
          const std::string key = in.path.string();
          if (!fingerprints.count(key)) fingerprints[key] = FingerprintInput(in.path);
          h.Update("input path " + key + " " + fingerprints[key].sha256 + "\n");
        }
      }
      hashes_[i] = h.HexDigest();
    }
    fingerprints_ = std::move(fingerprints);
  }

  bool Unchanged(size_t i) const {
    const ResolvedStage& s = p_.stages[i];
    auto it = state_.stages.find(s.name);
    std::error_code ec;
    return it != state_.stages.end() && it->second.status == "ok" && it->second.hash == hashes_[i] &&
           fs::is_directory(s.out_dir, ec);
  }

  // Runs stage i; false if it failed.
  bool RunStage(size_t i, const std::string& tag) {
    const ResolvedStage& s = p_.stages[i];
    StageOutcome& outcome = result_.stages[i];
    StageState& st = state_.stages[s.name];
    st = {"running", hashes_[i], 0, NowIso(), "", ""};
    WriteState(p_.run_dir, state_);
    WriteManifest("running");
    std::error_code ec;
    fs::remove_all(s.out_dir, ec);
    if (ec) throw RuntimeError("cannot remove the old " + s.out_dir.string() + ": " + ec.message());
    // Temporary folders of an interrupted earlier attempt (AtomicOutputDir's
    // "<stage>.tmp-PID"): nothing else names them.
    const std::string tmp_prefix = s.name + ".tmp-";
    for (const auto& e : fs::directory_iterator(p_.run_dir, ec))
      if (e.path().filename().string().rfind(tmp_prefix, 0) == 0) fs::remove_all(e.path(), ec);

    log_->Line(tag + ": " + JoinArgv(s.argv));
    // Each stage runs in this process: reset the kernel's peak so the stage's own peak
    // is measured (else it is the process's peak so far, an upper bound).
    ResetPeakRss();
    const auto t0 = std::chrono::steady_clock::now();
    int code = 0;
    std::string error;
    try {
      code = run_(s.argv);
      if (code != 0) error = "exited with code " + std::to_string(code);
    } catch (const std::exception& e) {
      error = e.what();
    } catch (...) {
      error = "unknown exception";
    }
    if (error.empty() && !fs::is_directory(s.out_dir, ec))
      error = "finished but wrote nothing to " + s.out_dir.string();
    outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.seconds = outcome.seconds;
    outcome.peak_rss_mb = PeakRssMb();
    st.peak_rss_mb = outcome.peak_rss_mb;
    st.ended = NowIso();
    if (error.empty()) {
      st.status = "ok";
      outcome.status = "ran";
      WriteState(p_.run_dir, state_);
      log_->Line(tag + ": ok in " + Seconds(outcome.seconds) + " s");
      WriteManifest("running");
      return true;
    }
    st.status = "failed";
    st.error = error;
    outcome.status = "failed";
    outcome.error = error;
    WriteState(p_.run_dir, state_);
    result_.exit_code = 1;
    result_.error = "stage '" + s.name + "' (" + s.command + ") failed: " + error;
    log_->Line("error: " + result_.error);
    return false;
  }

  void WriteManifest(const std::string& status) const {
    json j;
    j["pipeline"] = {{"name", p_.name}, {"file", p_.file.string()}, {"sha256", p_.file_sha256}};
    j["run_dir"] = p_.run_dir.string();
    j["inspectmap_version"] = InspectmapVersion();
    j["compiler"] = InspectmapCompiler();
    if (!o_.command_line.empty()) j["command_line"] = o_.command_line;
    j["options"] = {{"force", o_.force}, {"from", o_.from}, {"only", o_.only}};
    j["variables"] = p_.variables;
    j["dataset"] = p_.variables.count("dataset") ? p_.variables.at("dataset") : "";
    json inputs = json::array();
    for (const auto& [path, f] : fingerprints_) {
      std::error_code ec;
      inputs.push_back({{"path", path},
                        {"kind", fs::is_directory(path, ec) ? "folder" : "file"},
                        {"files", f.files},
                        {"bytes", f.bytes},
                        {"sha256", f.sha256}});
    }
    j["inputs"] = inputs;
    json seeds = json::object();
    json stages = json::array();
    for (size_t i = 0; i < p_.stages.size(); ++i) {
      const ResolvedStage& s = p_.stages[i];
      const StageOutcome* o = i < result_.stages.size() ? &result_.stages[i] : nullptr;
      json x;
      x["name"] = s.name;
      x["command"] = s.command;
      x["argv"] = s.argv;
      x["out"] = s.out_dir.string();
      x["config_hash"] = hashes_[i];
      json in = json::array();
      for (const ResolvedInput& r : s.inputs) {
        if (!r.stage.empty()) {
          in.push_back({{"stage", r.stage}, {"config_hash", hashes_[p_.Index(r.stage)]}});
        } else {
          auto it = fingerprints_.find(r.path.string());
          in.push_back({{"path", r.path.string()},
                        {"sha256", it == fingerprints_.end() ? "" : it->second.sha256}});
        }
      }
      x["inputs"] = in;
      std::string stage_status = o ? o->status : "not run";
      auto st = state_.stages.find(s.name);
      if (stage_status == "not run" && st != state_.stages.end() && st->second.status == "running")
        stage_status = "running";
      x["status"] = stage_status;
      x["seconds"] = o ? o->seconds : 0.0;
      if (o && o->peak_rss_mb > 0) x["peak_rss_mb"] = o->peak_rss_mb;
      if (o && !o->error.empty()) x["error"] = o->error;
      if (st != state_.stages.end()) {
        x["started"] = st->second.started;
        x["ended"] = st->second.ended;
        if (st->second.status == "ok")
          x["last_success"] = {{"seconds", st->second.seconds}, {"ended", st->second.ended},
                               {"peak_rss_mb", st->second.peak_rss_mb}};
      }
      if (!s.seed.empty()) {
        try {
          size_t used = 0;
          const long long v = std::stoll(s.seed, &used);
          seeds[s.name] = used == s.seed.size() ? json(v) : json(s.seed);
        } catch (const std::exception&) {
          seeds[s.name] = s.seed;
        }
      }
      stages.push_back(x);
    }
    j["seeds"] = seeds;
    j["stages"] = stages;
    j["started"] = start_iso_;
    j["ended"] = status == "running" ? "" : NowIso();
    j["status"] = status;
    j["seconds"] = result_.seconds;
    WriteFileAtomic(p_.run_dir / "manifest.json", j.dump(2) + "\n");
  }

  const ResolvedPipeline& p_;
  const PipelineRunOptions& o_;
  const StageRunner& run_;
  std::ostream& out_;
  std::vector<bool> selected_;
  std::vector<std::string> hashes_;
  std::map<std::string, InputFingerprint> fingerprints_;
  RunState state_;
  PipelineRunResult result_;
  std::optional<Log> log_;
  std::string start_iso_;
};

}  // namespace

PipelineRunResult RunPipeline(const ResolvedPipeline& pipeline, const PipelineRunOptions& options,
                              const StageRunner& runner) {
  return Runner(pipeline, options, runner).Run();
}

}  // namespace inspectmap
