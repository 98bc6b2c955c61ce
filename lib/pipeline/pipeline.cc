// Reading, checking and resolving pipeline files (see pipeline.h).
#include "pipeline/pipeline.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "util/sha256.h"
#include "util/error.h"

#ifndef INSPECTMAP_SOURCE_DIR
#define INSPECTMAP_SOURCE_DIR "."
#endif
#ifndef INSPECTMAP_VERSION
#define INSPECTMAP_VERSION "unknown"
#endif
#ifndef INSPECTMAP_COMPILER
#define INSPECTMAP_COMPILER "unknown"
#endif

namespace inspectmap {
namespace fs = std::filesystem;

const std::vector<std::string>& PipelineCommands() {
  static const std::vector<std::string> commands = {"simulate", "track",  "refine", "localise", "export",
                                                    "eval",     "report", "baseline"};
  return commands;
}

const std::vector<std::string>& PipelineBuiltinVariables() {
  static const std::vector<std::string> names = {"run", "dataset", "pipeline_dir", "source_dir"};
  return names;
}

fs::path InspectmapSourceDir() { return INSPECTMAP_SOURCE_DIR; }
std::string InspectmapVersion() { return INSPECTMAP_VERSION; }
std::string InspectmapCompiler() { return INSPECTMAP_COMPILER; }

const PipelineStage* Pipeline::Find(const std::string& n) const {
  const int i = Index(n);
  return i < 0 ? nullptr : &stages[i];
}
int Pipeline::Index(const std::string& n) const {
  for (size_t i = 0; i < stages.size(); ++i)
    if (stages[i].name == n) return static_cast<int>(i);
  return -1;
}
const ResolvedStage* ResolvedPipeline::Find(const std::string& n) const {
  const int i = Index(n);
  return i < 0 ? nullptr : &stages[i];
}
int ResolvedPipeline::Index(const std::string& n) const {
  for (size_t i = 0; i < stages.size(); ++i)
    if (stages[i].name == n) return static_cast<int>(i);
  return -1;
}

namespace {

constexpr const char* kStagePrefix = "stage:";

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out.empty() ? "none" : out;
}

bool IsIdentifier(const std::string& s, bool allow_dash) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || (allow_dash && c == '-');
    if (!ok) return false;
  }
  return true;
}

// Expands every ${NAME} in `text` by ref(NAME); "$${" is a literal "${". Throws
// InputError(file, line) for an unterminated or empty reference.
std::string Expand(const std::string& text, const std::function<std::string(const std::string&)>& ref,
                   const std::string& file, int64_t line) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text.compare(i, 3, "$${") == 0) {
      out += "${";
      i += 2;
      continue;
    }
    if (text.compare(i, 2, "${") != 0) {
      out += text[i];
      continue;
    }
    const size_t end = text.find('}', i + 2);
    if (end == std::string::npos)
      throw InputError(file, line, "unterminated '${' in '" + text + "' (write $${ for a literal ${)");
    const std::string name = text.substr(i + 2, end - i - 2);
    if (name.empty()) throw InputError(file, line, "empty '${}' in '" + text + "'");
    out += ref(name);
    i = end;
  }
  return out;
}

// The stage name of a "${stage:NAME}" reference name, or "" if it is a variable.
bool StageRef(const std::string& ref_name, std::string* stage) {
  if (ref_name.rfind(kStagePrefix, 0) != 0) return false;
  *stage = ref_name.substr(std::string(kStagePrefix).size());
  return true;
}

int64_t Line(const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

// A plain (unquoted) scalar true/false.
bool IsBool(const YAML::Node& node, bool* value) {
  if (!node.IsScalar() || node.Tag() == "!") return false;
  std::string s = node.Scalar();
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  if (s == "true") *value = true;
  else if (s == "false") *value = false;
  else return false;
  return true;
}

class Parser {
 public:
  Parser(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& what) const {
    throw InputError(file_, Line(node), what);
  }
  [[noreturn]] void Fail(int64_t line, const std::string& what) const {
    throw InputError(file_, line, what);
  }

  // The mapping's entries in file order; unknown and duplicate keys are errors.
  std::vector<std::pair<YAML::Node, YAML::Node>> Entries(const YAML::Node& map,
                                                         const std::vector<std::string>& known,
                                                         const std::string& where) const {
    std::vector<std::pair<YAML::Node, YAML::Node>> out;
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) Fail(key, "keys of " + where + " must be names");
      const std::string k = key.Scalar();
      if (!known.empty() && std::find(known.begin(), known.end(), k) == known.end())
        Fail(key, "unknown key '" + k + "' in " + where + " (known: " + JoinNames(known) + ")");
      if (!seen.insert(k).second) Fail(key, "duplicate key '" + k + "' in " + where);
      out.emplace_back(key, it->second);
    }
    return out;
  }

  std::string Scalar(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) Fail(node, what + " must be a single value");
    return node.Scalar();
  }

  PipelineArg Arg(const YAML::Node& key, const YAML::Node& value, const std::string& stage) const {
    PipelineArg arg;
    arg.name = key.Scalar();
    arg.line = Line(key);
    if (!IsIdentifier(arg.name, true) || arg.name[0] == '-')
      Fail(key, "argument name '" + arg.name + "' of stage '" + stage +
                    "' must be an option name without dashes (letters, digits, '_', '-')");
    if (arg.name == "out")
      Fail(key, "stage '" + stage + "': 'out' is set by the runner (RUN/" + stage + ")");
    auto item = [&](const YAML::Node& v) {
      if (!v.IsScalar() || v.IsNull())
        Fail(v, "argument '" + arg.name + "' of stage '" + stage +
                    "' must be a value or a list of values (use true for a flag)");
      return PipelineText{v.Scalar(), Line(v)};
    };
    bool b = false;
    if (value.IsNull()) {
      Fail(key, "argument '" + arg.name + "' of stage '" + stage +
                    "' has no value (use true for a flag)");
    } else if (IsBool(value, &b)) {
      arg.flag = b;
      if (!b) arg.name.clear();  // false: dropped
    } else if (value.IsSequence()) {
      if (value.size() == 0) Fail(value, "argument '" + arg.name + "' is an empty list");
      for (const YAML::Node& v : value) arg.values.push_back(item(v));
    } else if (value.IsScalar()) {
      arg.values.push_back(item(value));
    } else {
      Fail(value, "argument '" + arg.name + "' of stage '" + stage +
                      "' must be a value or a list of values, not a mapping");
    }
    return arg;
  }

  std::vector<PipelineText> TextList(const YAML::Node& node, const std::string& what) const {
    std::vector<PipelineText> out;
    if (node.IsScalar() && !node.IsNull()) {
      out.push_back({node.Scalar(), Line(node)});
      return out;
    }
    if (!node.IsSequence()) Fail(node, what + " must be a list");
    for (const YAML::Node& v : node) {
      if (!v.IsScalar() || v.IsNull()) Fail(v, "items of " + what + " must be single values");
      out.push_back({v.Scalar(), Line(v)});
    }
    return out;
  }

  PipelineStage Stage(const YAML::Node& node, size_t index) const {
    if (!node.IsMap())
      Fail(node, "stage " + std::to_string(index + 1) + " must be a mapping with name and command");
    PipelineStage stage;
    stage.line = Line(node);
    const std::string where = "stage " + std::to_string(index + 1);
    YAML::Node args, name_node, command_node;
    bool have_name = false, have_command = false;
    for (const auto& [key, value] : Entries(node, {"name", "command", "args", "inputs", "positional"}, where)) {
      const std::string k = key.Scalar();
      if (k == "name") {
        stage.name = Scalar(value, "stage name");
        stage.line = Line(key);
        name_node = value;
        have_name = true;
      } else if (k == "command") {
        stage.command = Scalar(value, "stage command");
        command_node = value;
        have_command = true;
      } else if (k == "args") {
        args = value;
      } else if (k == "inputs") {
        stage.inputs = TextList(value, "inputs of " + where);
      } else if (k == "positional") {
        stage.positional = TextList(value, "positional of " + where);
      }
    }
    if (!have_name) Fail(node, where + " has no name");
    if (!IsIdentifier(stage.name, true))
      Fail(name_node, "stage name '" + stage.name +
                          "' must be letters, digits, '_' and '-' (it names the folder RUN/" +
                          stage.name + ")");
    if (!have_command) Fail(node, "stage '" + stage.name + "' has no command");
    const auto& commands = PipelineCommands();
    if (std::find(commands.begin(), commands.end(), stage.command) == commands.end())
      Fail(command_node, "stage '" + stage.name + "': unknown command '" + stage.command +
                             "' (known: " + JoinNames(commands) + ")");
    if (args && !args.IsNull()) {
      if (!args.IsMap()) Fail(args, "args of stage '" + stage.name + "' must be a mapping");
      for (const auto& [key, value] : Entries(args, {}, "args of stage '" + stage.name + "'")) {
        PipelineArg arg = Arg(key, value, stage.name);
        if (!arg.name.empty()) stage.args.push_back(std::move(arg));
      }
    }
    return stage;
  }

  Pipeline Parse(const std::string& yaml, const fs::path& file) const {
    YAML::Node root;
    try {
      root = YAML::Load(yaml);
    } catch (const YAML::ParserException& e) {
      throw InputError(file_, e.mark.line + 1, "invalid YAML: " + e.msg);
    }
    if (!root || root.IsNull()) Fail(0, "empty pipeline file");
    if (!root.IsMap()) Fail(root, "a pipeline file is a mapping with name and stages");
    Pipeline p;
    p.file = file;
    YAML::Node stages, name_node;
    bool have_name = false;
    for (const auto& [key, value] :
         Entries(root, {"name", "variables", "dataset", "stages"}, "the pipeline")) {
      const std::string k = key.Scalar();
      if (k == "name") {
        p.name = Scalar(value, "name");
        name_node = value;
        have_name = true;
      } else if (k == "dataset") {
        if (!value.IsNull()) p.dataset = {Scalar(value, "dataset"), Line(value)};
      } else if (k == "stages") {
        stages = value;
      } else if (k == "variables") {
        if (value.IsNull()) continue;
        if (!value.IsMap()) Fail(value, "variables must be a mapping of name: value");
        for (const auto& [vk, vv] : Entries(value, {}, "variables")) {
          PipelineVariable var{vk.Scalar(), "", Line(vk)};
          if (!IsIdentifier(var.name, false))
            Fail(vk, "variable name '" + var.name + "' must be letters, digits and '_'");
          const auto& builtins = PipelineBuiltinVariables();
          if (std::find(builtins.begin(), builtins.end(), var.name) != builtins.end())
            Fail(vk, "variable '" + var.name + "' is built in (" + JoinNames(builtins) +
                         "); --out and --dataset set run and dataset");
          if (!vv.IsScalar() || vv.IsNull())
            Fail(vv.IsNull() ? vk : vv, "variable '" + var.name + "' must be a single value");
          var.value = vv.Scalar();
          p.variables.push_back(var);
        }
      }
    }
    if (!have_name) Fail(root, "the pipeline has no name");
    if (!IsIdentifier(p.name, true))
      Fail(name_node, "pipeline name '" + p.name + "' must be letters, digits, '_' and '-'");
    if (!stages || stages.IsNull()) Fail(root, "the pipeline has no stages");
    if (!stages.IsSequence() || stages.size() == 0)
      Fail(stages, "stages must be a non-empty list");
    for (size_t i = 0; i < stages.size(); ++i) {
      PipelineStage s = Stage(stages[i], i);
      if (const PipelineStage* other = p.Find(s.name))
        Fail(s.line, "duplicate stage name '" + s.name + "' (first at line " +
                         std::to_string(other->line) + ")");
      p.stages.push_back(std::move(s));
    }
    CheckReferences(p);
    return p;
  }

  // Stage references must name earlier stages; ${NAME} must be a known variable.
  void CheckReferences(const Pipeline& p) const {
    std::set<std::string> variables(PipelineBuiltinVariables().begin(),
                                    PipelineBuiltinVariables().end());
    for (const PipelineVariable& v : p.variables) variables.insert(v.name);
    std::vector<std::string> var_names(variables.begin(), variables.end());
    for (size_t i = 0; i < p.stages.size(); ++i) {
      const PipelineStage& s = p.stages[i];
      auto check_stage = [&](const std::string& target, int64_t line) {
        const int j = p.Index(target);
        if (j < 0)
          Fail(line, "stage '" + s.name + "' refers to unknown stage '" + target + "'");
        if (static_cast<size_t>(j) >= i)
          Fail(line, "stage '" + s.name + "' refers to stage '" + target +
                         "', which does not run before it");
      };
      auto check_text = [&](const PipelineText& t) {
        Expand(
            t.text,
            [&](const std::string& ref) {
              std::string target;
              if (StageRef(ref, &target)) check_stage(target, t.line);
              else if (!variables.count(ref))
                Fail(t.line, "unknown variable '${" + ref + "}' (known: " + JoinNames(var_names) +
                                 ", and ${stage:NAME})");
              return std::string();
            },
            file_, t.line);
      };
      for (const PipelineText& t : s.positional) check_text(t);
      for (const PipelineArg& a : s.args)
        for (const PipelineText& t : a.values) check_text(t);
      for (const PipelineText& t : s.inputs) {
        if (t.text.rfind(kStagePrefix, 0) == 0) check_stage(t.text.substr(6), t.line);
        else check_text(t);
      }
    }
    for (const PipelineVariable& v : p.variables)
      Expand(
          v.value,
          [&](const std::string& ref) {
            std::string target;
            if (StageRef(ref, &target))
              Fail(v.line, "variable '" + v.name +
                               "' refers to a stage: use ${stage:NAME} in a stage's args");
            if (!variables.count(ref))
              Fail(v.line, "unknown variable '${" + ref + "}' in variable '" + v.name + "'");
            return std::string();
          },
          file_, v.line);
    if (!p.dataset.text.empty())
      Expand(
          p.dataset.text,
          [&](const std::string& ref) {
            if (ref == "dataset" || ref == "run" || !variables.count(ref))
              Fail(p.dataset.line, "dataset: cannot use '${" + ref + "}'");
            return std::string();
          },
          file_, p.dataset.line);
  }

 private:
  std::string file_;
};

// Variable values for one run: built-ins, the file's variables with --set applied,
// expanded on first use (so an unused variable that needs ${dataset} is no error).
class Variables {
 public:
  Variables(const Pipeline& p, const PipelineSettings& settings, const fs::path& run_dir)
      : file_(p.file.string()) {
    fs::path pipeline_dir = p.file.parent_path();
    if (pipeline_dir.empty()) pipeline_dir = ".";
    const fs::path source_dir =
        settings.source_dir.empty() ? InspectmapSourceDir() : settings.source_dir;
    values_["run"] = run_dir.string();
    values_["pipeline_dir"] = pipeline_dir.string();
    values_["source_dir"] = source_dir.string();
    for (const PipelineVariable& v : p.variables) raw_[v.name] = {v.value, v.line, file_};
    for (const std::string& item : settings.overrides) {
      const size_t eq = item.find('=');
      if (eq == std::string::npos || eq == 0)
        throw UsageError("--set '" + item + "': expected name=value (a pipeline variable)");
      const std::string name = item.substr(0, eq);
      auto it = raw_.find(name);
      if (it == raw_.end()) {
        std::vector<std::string> names;
        for (const PipelineVariable& v : p.variables) names.push_back(v.name);
        const auto& b = PipelineBuiltinVariables();
        const bool builtin = std::find(b.begin(), b.end(), name) != b.end();
        throw InputError("--set", 0,
                         "'" + name + "' is not a variable of " + file_ +
                             (builtin ? " (it is built in: use --out or --dataset)"
                                      : " (variables: " + JoinNames(names) + ")"));
      }
      it->second = {item.substr(eq + 1), 0, "--set " + name};
    }
    // ${dataset}: --dataset, else the file's dataset: (which may use variables).
    if (!settings.dataset.empty()) {
      values_["dataset"] = settings.dataset;
    } else if (!p.dataset.text.empty()) {
      values_["dataset"] = Expand(
          p.dataset.text, [&](const std::string& ref) { return Get(ref, file_, p.dataset.line); },
          file_, p.dataset.line);
    } else {
      dataset_missing_ = true;
    }
  }

  std::string Get(const std::string& name, const std::string& file, int64_t line) {
    if (name == "dataset" && dataset_missing_)
      throw InputError(file, line,
                       "${dataset} is not set: pass --dataset DIR (or give `dataset:` in the "
                       "pipeline)");
    if (auto it = values_.find(name); it != values_.end()) return it->second;
    auto it = raw_.find(name);
    if (it == raw_.end()) throw InputError(file, line, "unknown variable '${" + name + "}'");
    if (std::find(active_.begin(), active_.end(), name) != active_.end())
      throw InputError(it->second.origin, it->second.line,
                       "variables refer to each other in a cycle: " + JoinNames(active_) + ", " +
                           name);
    active_.push_back(name);
    const Raw raw = it->second;
    const std::string value = Expand(
        raw.text,
        [&](const std::string& ref) {
          std::string target;
          if (StageRef(ref, &target))
            throw InputError(raw.origin, raw.line,
                             "a variable cannot refer to a stage: use ${stage:NAME} in args");
          return Get(ref, raw.origin, raw.line);
        },
        raw.origin, raw.line);
    active_.pop_back();
    values_[name] = value;
    return value;
  }

  // Every value that can be expanded (for the manifest); others keep their text.
  std::map<std::string, std::string> All() {
    std::map<std::string, std::string> out;
    for (const auto& [name, raw] : raw_) {
      try {
        out[name] = Get(name, raw.origin, raw.line);
      } catch (const InputError&) {
        out[name] = raw.text;
      }
    }
    for (const auto& [name, value] : values_) out[name] = value;
    if (dataset_missing_) out["dataset"] = "";
    return out;
  }

 private:
  struct Raw {
    std::string text;
    int64_t line = 0;
    std::string origin;
  };
  std::string file_;
  std::map<std::string, std::string> values_;  // built-ins and expanded variables
  std::map<std::string, Raw> raw_;
  std::vector<std::string> active_;
  bool dataset_missing_ = false;
};

}  // namespace

Pipeline ParsePipeline(const std::string& yaml, const fs::path& file) {
  Pipeline p = Parser(file.string()).Parse(yaml, file);
  p.file_sha256 = Sha256Hex(yaml);
  return p;
}

Pipeline LoadPipeline(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string(), 0, "pipeline file does not exist");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (!in && !in.eof()) throw InputError(file.string(), 0, "cannot read the pipeline file");
  return ParsePipeline(ss.str(), file);
}

void CheckStageOptions(const Pipeline& p, const OptionLister& lister) {
  std::map<std::string, std::optional<std::vector<std::string>>> known;
  for (const PipelineStage& s : p.stages) {
    if (!known.count(s.command)) known[s.command] = lister(s.command);
    const auto& options = known[s.command];
    if (!options) continue;
    for (const PipelineArg& a : s.args) {
      if (std::find(options->begin(), options->end(), a.name) != options->end()) continue;
      std::vector<std::string> names;
      for (const std::string& o : *options)
        if (o != "out" && o != "help") names.push_back(o);
      throw InputError(p.file.string(), a.line,
                       "stage '" + s.name + "': " + s.command + " has no option --" + a.name +
                           " (its options: " + JoinNames(names) + ")");
    }
  }
}

ResolvedPipeline ResolvePipeline(const Pipeline& p, const PipelineSettings& settings) {
  ResolvedPipeline r;
  r.file = p.file;
  r.file_sha256 = p.file_sha256;
  r.name = p.name;
  r.run_dir = settings.run_dir.empty() ? fs::path("runs") / p.name
                                       : settings.run_dir.lexically_normal();
  if (r.run_dir.has_filename() == false && r.run_dir.has_parent_path())
    r.run_dir = r.run_dir.parent_path();  // "runs/demo/" -> "runs/demo"
  const std::string file = p.file.string();
  Variables vars(p, settings, r.run_dir);

  for (const PipelineStage& s : p.stages) {
    ResolvedStage rs;
    rs.name = s.name;
    rs.command = s.command;
    rs.out_dir = r.run_dir / s.name;
    std::vector<std::string> stage_inputs;
    auto add_stage = [&](const std::string& name) {
      if (std::find(stage_inputs.begin(), stage_inputs.end(), name) == stage_inputs.end())
        stage_inputs.push_back(name);
    };
    auto expand = [&](const PipelineText& t, std::vector<std::string>* refs) {
      return Expand(
          t.text,
          [&](const std::string& ref) {
            std::string target;
            if (StageRef(ref, &target)) {
              if (refs) refs->push_back(target);
              return (r.run_dir / target).string();
            }
            return vars.Get(ref, file, t.line);
          },
          file, t.line);
    };
    rs.argv.push_back(s.command);
    std::vector<std::string> refs;
    for (const PipelineText& t : s.positional) rs.argv.push_back(expand(t, &refs));
    for (const PipelineArg& a : s.args) {
      if (a.flag) {
        rs.argv.push_back("--" + a.name);
        continue;
      }
      for (const PipelineText& t : a.values) {
        rs.argv.push_back("--" + a.name);
        rs.argv.push_back(expand(t, &refs));
        if (a.name == "seed" && rs.seed.empty()) rs.seed = rs.argv.back();
      }
    }
    rs.argv.push_back("--out");
    rs.argv.push_back(rs.out_dir.string());
    for (const std::string& name : refs) add_stage(name);

    std::vector<ResolvedInput> external;
    for (const PipelineText& t : s.inputs) {
      if (t.text.rfind(kStagePrefix, 0) == 0) {
        add_stage(t.text.substr(6));
        continue;
      }
      std::vector<std::string> input_refs;
      const fs::path path = expand(t, &input_refs);
      if (!input_refs.empty()) {  // a path inside a stage's folder: that stage is the input
        for (const std::string& name : input_refs) add_stage(name);
        continue;
      }
      std::error_code ec;
      if (!fs::exists(path, ec)) {
        std::string hint;
        const fs::path rel = path.lexically_normal().lexically_relative(r.run_dir);
        if (!rel.empty() && *rel.begin() != "..")
          hint = " (an output of a stage is an input as stage:NAME or ${stage:NAME}/...)";
        throw InputError(file, t.line,
                         "input of stage '" + s.name + "' does not exist: " + path.string() + hint);
      }
      external.push_back({"", path, fs::is_directory(path, ec)});
    }
    for (const std::string& name : stage_inputs) rs.inputs.push_back({name, r.run_dir / name, true});
    for (ResolvedInput& in : external) rs.inputs.push_back(std::move(in));
    r.stages.push_back(std::move(rs));
  }
  r.variables = vars.All();
  return r;
}

}  // namespace inspectmap
