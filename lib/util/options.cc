#include "util/options.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

namespace inspectmap {

struct YamlOptionReader::Impl {
  std::string origin;
  YAML::Node root;
  // Stack of (node, path) for nested sections, and the keys consumed in each.
  struct Level {
    YAML::Node node;
    std::string path;
    std::set<std::string> used;
  };
  std::vector<Level> stack;

  std::string Where(const YAML::Node& node) const {
    const YAML::Mark mark = node.Mark();
    if (mark.line >= 0) return origin + ":" + std::to_string(mark.line + 1);
    return origin;
  }
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& message) const {
    const YAML::Mark mark = node.Mark();
    throw InputError(origin, mark.line >= 0 ? mark.line + 1 : 0, message);
  }
  std::string Key(const char* key) const {
    return stack.back().path.empty() ? key : stack.back().path + "." + key;
  }
  // Returns the node for `key` in the current section, or an invalid node.
  YAML::Node Lookup(const char* key) {
    Level& level = stack.back();
    if (!level.node || !level.node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    YAML::Node value = level.node[key];
    if (value) level.used.insert(key);
    return value;
  }
  template <typename T>
  void Scalar(const char* key, T* out, const char* type_name) {
    YAML::Node value = Lookup(key);
    if (!value) return;
    if (!value.IsScalar()) Fail(value, "option '" + Key(key) + "' must be a " + type_name);
    try {
      *out = value.as<T>();
    } catch (const YAML::Exception&) {
      Fail(value, "option '" + Key(key) + "' must be a " + type_name + ", got '" +
                      value.Scalar() + "'");
    }
  }
};

YamlOptionReader::YamlOptionReader() : impl_(std::make_unique<Impl>()) {}

YamlOptionReader::YamlOptionReader(const std::filesystem::path& file, const std::string& section,
                                   bool section_required)
    : impl_(std::make_unique<Impl>()) {
  impl_->origin = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw InputError(impl_->origin, 0, "file does not exist");
  try {
    impl_->root = YAML::LoadFile(file.string());
  } catch (const YAML::ParserException& e) {
    throw InputError(impl_->origin, e.mark.line + 1, "invalid YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(impl_->origin, 0, std::string("cannot read YAML: ") + e.what());
  }
  YAML::Node node = impl_->root;
  if (!section.empty()) {
    node = impl_->root.IsMap() ? impl_->root[section] : YAML::Node();
    if (!node && section_required)
      throw InputError(impl_->origin, 0, "missing section '" + section + "'");
  }
  if (node && !node.IsNull() && !node.IsMap())
    impl_->Fail(node, "expected a mapping of option keys");
  impl_->stack.push_back({node, "", {}});
}

std::unique_ptr<YamlOptionReader> YamlOptionReader::FromString(const std::string& yaml,
                                                               const std::string& origin) {
  std::unique_ptr<YamlOptionReader> reader(new YamlOptionReader());
  reader->impl_->origin = origin;
  try {
    reader->impl_->root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw InputError(origin, e.mark.line + 1, "invalid YAML: " + e.msg);
  }
  if (reader->impl_->root && !reader->impl_->root.IsNull() && !reader->impl_->root.IsMap())
    reader->impl_->Fail(reader->impl_->root, "expected a mapping of option keys");
  reader->impl_->stack.push_back({reader->impl_->root, "", {}});
  return reader;
}

YamlOptionReader::~YamlOptionReader() = default;

void YamlOptionReader::Field(const char* key, bool* value, const char*) {
  impl_->Scalar(key, value, "boolean (true/false)");
}
void YamlOptionReader::Field(const char* key, int* value, const char*) {
  impl_->Scalar(key, value, "integer");
}
void YamlOptionReader::Field(const char* key, int64_t* value, const char*) {
  impl_->Scalar(key, value, "integer");
}
void YamlOptionReader::Field(const char* key, double* value, const char*) {
  impl_->Scalar(key, value, "number");
  if (!std::isfinite(*value)) {
    impl_->Fail(impl_->Lookup(key), "option '" + impl_->Key(key) + "' must be finite");
  }
}
void YamlOptionReader::Field(const char* key, std::string* value, const char*) {
  impl_->Scalar(key, value, "string");
}
void YamlOptionReader::Field(const char* key, std::vector<double>* value, const char*) {
  YAML::Node node = impl_->Lookup(key);
  if (!node) return;
  if (!node.IsSequence())
    impl_->Fail(node, "option '" + impl_->Key(key) + "' must be a list of numbers");
  std::vector<double> out;
  for (const auto& item : node) {
    try {
      out.push_back(item.as<double>());
    } catch (const YAML::Exception&) {
      impl_->Fail(item, "option '" + impl_->Key(key) + "' must be a list of numbers");
    }
    if (!std::isfinite(out.back()))
      impl_->Fail(item, "option '" + impl_->Key(key) + "' holds a non-finite number");
  }
  *value = std::move(out);
}

bool YamlOptionReader::BeginSection(const char* key) {
  YAML::Node node = impl_->Lookup(key);
  if (!node || node.IsNull()) return false;
  if (!node.IsMap()) impl_->Fail(node, "option '" + impl_->Key(key) + "' must be a mapping");
  impl_->stack.push_back({node, impl_->Key(key), {}});
  return true;
}

void YamlOptionReader::EndSection() {
  Impl::Level level = impl_->stack.back();
  impl_->stack.pop_back();
  // Unknown keys inside a section are reported at once.
  for (const auto& kv : level.node) {
    const std::string k = kv.first.as<std::string>();
    if (!level.used.count(k))
      impl_->Fail(kv.first, "unknown option '" + level.path + "." + k + "'");
  }
}

void YamlOptionReader::Finish() {
  const Impl::Level& level = impl_->stack.front();
  if (!level.node || !level.node.IsMap()) return;
  for (const auto& kv : level.node) {
    const std::string k = kv.first.as<std::string>();
    if (!level.used.count(k)) impl_->Fail(kv.first, "unknown option '" + k + "'");
  }
}

struct YamlOptionWriter::Impl {
  std::ostringstream out;
  int indent = 0;
  void Line(const char* key, const std::string& value, const char* doc) {
    out << std::string(indent * 2, ' ') << key << ": " << value;
    if (doc && *doc) out << "  # " << doc;
    out << "\n";
  }
};

YamlOptionWriter::YamlOptionWriter() : impl_(std::make_unique<Impl>()) {}
YamlOptionWriter::~YamlOptionWriter() = default;

namespace {
std::string FormatDouble(double v) {
  std::ostringstream s;
  s << std::setprecision(std::numeric_limits<double>::max_digits10 - 2) << v;
  return s.str();
}
std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

void YamlOptionWriter::Field(const char* key, bool* value, const char* doc) {
  impl_->Line(key, *value ? "true" : "false", doc);
}
void YamlOptionWriter::Field(const char* key, int* value, const char* doc) {
  impl_->Line(key, std::to_string(*value), doc);
}
void YamlOptionWriter::Field(const char* key, int64_t* value, const char* doc) {
  impl_->Line(key, std::to_string(*value), doc);
}
void YamlOptionWriter::Field(const char* key, double* value, const char* doc) {
  impl_->Line(key, FormatDouble(*value), doc);
}
void YamlOptionWriter::Field(const char* key, std::string* value, const char* doc) {
  impl_->Line(key, Quote(*value), doc);
}
void YamlOptionWriter::Field(const char* key, std::vector<double>* value, const char* doc) {
  std::string s = "[";
  for (size_t i = 0; i < value->size(); ++i) s += (i ? ", " : "") + FormatDouble((*value)[i]);
  impl_->Line(key, s + "]", doc);
}
bool YamlOptionWriter::BeginSection(const char* key) {
  impl_->out << std::string(impl_->indent * 2, ' ') << key << ":\n";
  ++impl_->indent;
  return true;
}
void YamlOptionWriter::EndSection() { --impl_->indent; }
std::string YamlOptionWriter::str() const { return impl_->out.str(); }

void CheckOption(bool ok, const char* name, const std::string& what) {
  if (!ok) throw InputError(std::string("option '") + name + "' " + what);
}

std::string OverridesToYaml(const std::vector<std::string>& overrides) {
  YAML::Node root(YAML::NodeType::Map);
  for (const std::string& item : overrides) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError("--set '" + item + "': expected key=value (e.g. tracking.min_inliers=40)");
    const std::string key = item.substr(0, eq);
    std::vector<std::string> parts;
    for (size_t start = 0;;) {
      const size_t dot = key.find('.', start);
      parts.push_back(key.substr(start, dot == std::string::npos ? dot : dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    YAML::Node value;
    try {
      value = YAML::Load(item.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw UsageError("--set '" + item + "': bad value: " + e.msg);
    }
    std::vector<YAML::Node> chain = {root};
    for (size_t k = 0; k < parts.size(); ++k) {
      if (parts[k].empty()) throw UsageError("--set '" + item + "': empty key component");
      if (k + 1 == parts.size()) {
        chain.back()[parts[k]] = value;
      } else {
        YAML::Node child = chain.back()[parts[k]];
        if (!child.IsMap()) {
          chain.back()[parts[k]] = YAML::Node(YAML::NodeType::Map);
          child = chain.back()[parts[k]];
        }
        chain.push_back(child);
      }
    }
  }
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace inspectmap
