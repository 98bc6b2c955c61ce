#include "pipeline/batch.h"

#include <yaml-cpp/yaml.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/log.h"

namespace inspectmap {
namespace fs = std::filesystem;

size_t BatchSpec::JobCount() const {
  size_t n = 0;
  for (const BatchSystem& s : systems) n += s.datasets.size() * static_cast<size_t>(repeats);
  return n;
}

namespace {

// One mapping's keys checked against the known ones; errors at the node's line.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void Fail(const YAML::Node& n, const std::string& what) const {
    throw InputError(file_, n.Mark().line >= 0 ? n.Mark().line + 1 : 0, what);
  }
  void Keys(const YAML::Node& map, const std::set<std::string>& known, const std::string& where) const {
    if (!map.IsMap()) Fail(map, where + " must be a mapping");
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string k = it->first.as<std::string>();
      if (!known.count(k)) {
        std::string list;
        for (const std::string& x : known) list += (list.empty() ? "" : ", ") + x;
        Fail(it->first, "unknown key '" + k + "' in " + where + " (known: " + list + ")");
      }
      if (!seen.insert(k).second) Fail(it->first, "duplicate key '" + k + "' in " + where);
    }
  }
  std::string Str(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) Fail(n, what + " must be a single value");
    return n.as<std::string>();
  }
  template <typename T>
  T Num(const YAML::Node& n, const std::string& what) const {
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      Fail(n, what + " must be a number");
    }
  }
  std::vector<std::string> List(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence()) Fail(n, what + " must be a list");
    std::vector<std::string> out;
    for (const YAML::Node& v : n) out.push_back(Str(v, "items of " + what));
    return out;
  }
  void Name(const YAML::Node& n, const std::string& what) const {
    static const std::regex ok("[A-Za-z0-9_][A-Za-z0-9_.-]*");
    if (!std::regex_match(Str(n, what), ok))
      Fail(n, what + " '" + n.as<std::string>() + "' must use letters, digits, _ . and -");
  }
  // The entries of the non-empty list root[key].
  YAML::Node Entries(const YAML::Node& root, const std::string& key) const {
    if (!root[key] || !root[key].IsSequence() || root[key].size() == 0)
      Fail(root, "the batch needs a non-empty list of " + key);
    return root[key];
  }
  // One entry's keys checked and its name, unique among `names`.
  std::string EntryName(const YAML::Node& e, const std::set<std::string>& keys, const std::string& what,
                        std::set<std::string>* names) const {
    Keys(e, keys, "a " + what);
    if (!e["name"]) Fail(e, "a " + what + " has no name");
    Name(e["name"], what + " name");
    const std::string name = e["name"].as<std::string>();
    if (!names->insert(name).second) Fail(e["name"], what + " '" + name + "' is listed twice");
    return name;
  }

 private:
  std::string file_;
};

// ${NAME} from the environment (paths only; an unset variable is an error).
std::string ExpandEnv(const Reader& r, const YAML::Node& node, std::string p) {
  for (size_t a = p.find("${"); a != std::string::npos; a = p.find("${", a)) {
    const size_t b = p.find('}', a);
    if (b == std::string::npos) r.Fail(node, "unclosed ${ in '" + p + "'");
    const std::string name = p.substr(a + 2, b - a - 2);
    const char* v = std::getenv(name.c_str());
    if (!v) r.Fail(node, "environment variable " + name + " is not set (used in '" + p + "')");
    p.replace(a, b - a + 1, v);
    a += std::string(v).size();
  }
  return p;
}

std::string Absolute(const fs::path& base, const std::string& p) {
  if (p.empty()) return p;
  const fs::path path(p);
  return (path.is_absolute() ? path : base / path).lexically_normal().string();
}

}  // namespace

BatchSpec LoadBatch(const fs::path& file) {
  const std::string f = file.string();
  if (!fs::is_regular_file(file)) throw InputError(f, 0, "no such batch file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(f);
  } catch (const YAML::ParserException& e) {
    throw InputError(f, e.mark.line + 1, e.msg);
  }
  const Reader r(f);
  const fs::path base = fs::absolute(file).parent_path();
  r.Keys(root, {"name", "repeats", "datasets", "systems", "baselines", "compare", "resources"}, "the batch");
  BatchSpec b;
  b.file = fs::absolute(file);
  if (!root["name"]) r.Fail(root, "the batch has no name");
  r.Name(root["name"], "name");
  b.name = root["name"].as<std::string>();
  if (root["repeats"]) {
    b.repeats = r.Num<int>(root["repeats"], "repeats");
    if (b.repeats < 1 || b.repeats > 100) r.Fail(root["repeats"], "repeats must be 1..100");
  }
  std::set<std::string> ds_names;
  for (const YAML::Node& d : r.Entries(root, "datasets")) {
    BatchDataset x;
    x.name = r.EntryName(d, {"name", "path", "simulate", "duration_s", "set", "reference"}, "data set",
                         &ds_names);
    if (!!d["path"] == !!d["simulate"])
      r.Fail(d, "data set '" + x.name + "' needs exactly one of path and simulate");
    if (d["path"]) {
      x.path = Absolute(base, ExpandEnv(r, d["path"], r.Str(d["path"], "path")));
      if (!fs::exists(x.path))
        r.Fail(d["path"], "data set '" + x.name + "': no such folder " + x.path);
    } else {
      x.simulate = Absolute(base, ExpandEnv(r, d["simulate"], r.Str(d["simulate"], "simulate")));
      if (!fs::is_regular_file(x.simulate))
        r.Fail(d["simulate"], "data set '" + x.name + "': no such scenario " + x.simulate);
      if (d["set"])
        for (const std::string& kv : r.List(d["set"], "set")) {
          if (kv.find('=') == std::string::npos) r.Fail(d["set"], "set items are name=value, not '" + kv + "'");
          x.set.push_back(ExpandEnv(r, d["set"], kv));
        }
      if (d["duration_s"]) {
        x.duration_s = r.Num<double>(d["duration_s"], "duration_s");
        if (!(x.duration_s > 0)) r.Fail(d["duration_s"], "duration_s must be > 0");
      }
    }
    if (!d["reference"]) r.Fail(d, "data set '" + x.name + "' has no reference (ground truth)");
    x.reference = ExpandEnv(r, d["reference"], r.Str(d["reference"], "reference"));
    if (!x.path.empty() && x.reference.find(":/") == std::string::npos) {
      const fs::path ref = fs::path(x.reference).is_absolute() ? fs::path(x.reference)
                                                               : fs::path(x.path) / x.reference;
      if (!fs::exists(ref)) r.Fail(d["reference"], "data set '" + x.name + "': no reference " + ref.string());
    }
    b.datasets.push_back(x);
  }
  std::set<std::string> names;
  for (const YAML::Node& s : r.Entries(root, "systems")) {
    BatchSystem x;
    x.name = r.EntryName(s, {"name", "pipeline", "set", "trajectory", "align", "datasets"}, "system", &names);
    if (!s["pipeline"]) r.Fail(s, "system '" + x.name + "' has no pipeline");
    x.pipeline = Absolute(base, ExpandEnv(r, s["pipeline"], r.Str(s["pipeline"], "pipeline")));
    if (!fs::is_regular_file(x.pipeline))
      r.Fail(s["pipeline"], "system '" + x.name + "': no such pipeline " + x.pipeline);
    if (s["set"]) x.set = r.List(s["set"], "set");
    for (const std::string& kv : x.set)
      if (kv.find('=') == std::string::npos) r.Fail(s["set"], "set items are name=value, not '" + kv + "'");
    if (s["trajectory"]) x.trajectory = r.Str(s["trajectory"], "trajectory");
    if (s["align"]) x.align = r.Str(s["align"], "align");
    if (s["datasets"]) {
      x.datasets = r.List(s["datasets"], "datasets");
      for (const std::string& d : x.datasets)
        if (!ds_names.count(d)) r.Fail(s["datasets"], "system '" + x.name + "' names unknown data set '" + d + "'");
    } else {
      for (const BatchDataset& d : b.datasets) x.datasets.push_back(d.name);
    }
    b.systems.push_back(x);
  }
  if (root["baselines"]) {
    if (!root["baselines"].IsSequence()) r.Fail(root["baselines"], "baselines must be a list");
    for (const YAML::Node& s : root["baselines"]) {
      r.Keys(s, {"name", "pattern", "align"}, "a baseline");
      if (!s["name"] || !s["pattern"]) r.Fail(s, "a baseline needs a name and a pattern");
      r.Name(s["name"], "baseline name");
      BatchBaseline x{s["name"].as<std::string>(),
                      Absolute(base, ExpandEnv(r, s["pattern"], r.Str(s["pattern"], "pattern"))),
                      s["align"] ? r.Str(s["align"], "align") : ""};
      if (!names.insert(x.name).second) r.Fail(s["name"], "'" + x.name + "' is listed twice");
      if (x.pattern.find("{seq}") == std::string::npos)
        r.Fail(s["pattern"], "baseline '" + x.name + "': the pattern needs {seq}");
      b.baselines.push_back(x);
    }
  }
  if (root["compare"]) {
    const YAML::Node c = root["compare"];
    r.Keys(c, {"metric", "align", "max_diff_s"}, "compare");
    if (c["metric"]) b.metric = r.Str(c["metric"], "metric");
    if (c["align"]) b.align = r.Str(c["align"], "align");
    if (c["max_diff_s"]) b.max_diff_s = r.Num<double>(c["max_diff_s"], "max_diff_s");
  }
  if (root["resources"]) {
    const YAML::Node c = root["resources"];
    r.Keys(c, {"threads", "mem_mb", "runtime_min"}, "resources");
    if (c["threads"]) b.threads = r.Num<int>(c["threads"], "threads");
    if (c["mem_mb"]) b.mem_mb = r.Num<int>(c["mem_mb"], "mem_mb");
    if (c["runtime_min"]) b.runtime_min = r.Num<int>(c["runtime_min"], "runtime_min");
    if (b.threads < 1 || b.mem_mb < 1 || b.runtime_min < 1)
      r.Fail(c, "resources must be positive");
  }
  return b;
}

std::string BatchConfigJson(const BatchSpec& b, const std::string& inspectmap, const std::string& python) {
  nlohmann::json j;
  j["name"] = b.name;
  j["batch_file"] = b.file.string();
  j["inspectmap"] = inspectmap;
  j["python"] = python;
  j["repeats"] = b.repeats;
  for (const BatchDataset& d : b.datasets)
    j["datasets"].push_back({{"name", d.name},
                             {"path", d.path},
                             {"simulate", d.simulate},
                             {"duration_s", d.duration_s},
                             {"set", d.set},
                             {"reference", d.reference}});
  for (const BatchSystem& s : b.systems)
    j["systems"].push_back({{"name", s.name},
                            {"pipeline", s.pipeline},
                            {"set", s.set},
                            {"trajectory", s.trajectory},
                            {"align", s.align},
                            {"datasets", s.datasets}});
  j["baselines"] = nlohmann::json::array();
  for (const BatchBaseline& x : b.baselines)
    j["baselines"].push_back({{"name", x.name}, {"pattern", x.pattern}, {"align", x.align}});
  j["compare"] = {{"metric", b.metric}, {"align", b.align}, {"max_diff_s", b.max_diff_s}};
  j["resources"] = {{"threads", b.threads}, {"mem_mb", b.mem_mb}, {"runtime_min", b.runtime_min}};
  return j.dump(2) + "\n";
}

fs::path BatchSnakefile() {
  const char* env = std::getenv("INSPECTMAP_BATCH_DIR");
  const fs::path dir = env && *env ? fs::path(env) : fs::path(INSPECTMAP_SOURCE_DIR) / "pipelines/batch";
  return dir / "Snakefile";
}

namespace {

// Runs argv (PATH lookup) with this process's stdout / stderr; its exit code, or -1
// when it cannot start. `quiet` sends its output to /dev/null.
int Spawn(const std::vector<std::string>& argv, bool quiet = false) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (quiet) {
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  }
  pid_t pid;
  const int rc = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

BatchRunResult RunBatch(const BatchSpec& spec, const BatchRunOptions& o) {
  BatchRunResult result;
  if (o.cores < 1) throw InputError("batch: --cores must be >= 1");
  if (Spawn({o.snakemake, "--version"}, true) != 0)
    throw InputError("batch: '" + o.snakemake + "' does not run (Debian package snakemake; "
                     "scripts/setup.sh installs it)");
  bool slurm = o.slurm;
  if (slurm && Spawn({"scontrol", "ping"}, true) != 0) {
    if (!o.local_fallback)
      throw InputError("batch: the Slurm cluster does not answer (`scontrol ping` failed); "
                       "start slurmctld, run without --slurm, or add --local-fallback");
    log::Warn("batch: the Slurm cluster does not answer; running locally (--local-fallback)");
    result.notes.push_back("Slurm did not answer: ran locally");
    result.ran_locally_instead = true;
    slurm = false;
  }
  fs::create_directories(o.out / "logs" / "slurm");  // sbatch does not create --output's folder
  // Rewritten only when it changes: compare and the report depend on it, so a batch
  // that gains a system or a data set re-runs them (and so the new runs).
  const std::string config = BatchConfigJson(spec, o.inspectmap, o.python);
  std::string old;
  if (std::ifstream in(o.out / "batch.json"); in) old.assign(std::istreambuf_iterator<char>(in), {});
  if (old != config) WriteFileAtomic(o.out / "batch.json", config);
  if (o.retry_failed) {
    bool removed = false;
    for (const BatchSystem& s : spec.systems)
      for (const std::string& d : s.datasets)
        for (int k = 1; k <= spec.repeats; ++k) {
          const fs::path st = o.out / "runs" / d / s.name / ("run" + std::to_string(k) + ".status.json");
          if (!fs::exists(st)) continue;
          std::ifstream in(st);
          const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
          if (j.is_discarded() || !j.value("ok", false)) removed = fs::remove(st) || removed;
        }
    if (removed) {  // the table and the page depend on them
      fs::remove(o.out / "compare" / "table.csv");
      fs::remove(o.out / "report" / "index.html");
    }
  }
  std::vector<std::string> argv{o.snakemake, "--snakefile", BatchSnakefile().string(),
                                "--directory", o.out.string(), "--configfile",
                                (o.out / "batch.json").string(), "--cores",
                                std::to_string(o.cores), "--keep-going", "--rerun-incomplete"};
  // Slurm: the profile beside the Snakefile (sbatch per job, states from scontrol).
  const std::string profile =
      !o.profile.empty() ? o.profile : slurm ? (BatchSnakefile().parent_path() / "slurm").string() : "";
  if (!profile.empty()) argv.insert(argv.end(), {"--profile", profile});
  if (o.dry_run) argv.push_back("--dry-run");
  const auto t0 = std::chrono::steady_clock::now();
  result.exit_code = Spawn(argv);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (result.exit_code < 0) throw RuntimeError("batch: snakemake could not be started");
  for (const BatchSystem& s : spec.systems)
    for (const std::string& d : s.datasets)
      for (int k = 1; k <= spec.repeats; ++k) {
        const fs::path st = o.out / "runs" / d / s.name / ("run" + std::to_string(k) + ".status.json");
        if (!fs::exists(st)) continue;
        std::ifstream in(st);
        const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
        if (j.is_discarded()) continue;
        ++result.runs;
        result.failed += !j.value("ok", false);
        result.run_seconds_summed += j.value("seconds", 0.0);
      }
  for (const BatchDataset& d : spec.datasets) {
    if (d.simulate.empty()) continue;
    std::ifstream in(o.out / "data" / (d.name + ".status.json"));
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (!j.is_discarded()) result.simulation_seconds_summed += j.value("seconds", 0.0);
  }
  return result;
}

}  // namespace inspectmap
