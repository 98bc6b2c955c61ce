// Options structs and their YAML files.
//
// Every component declares
//
//   struct FooOptions {
//     double max_gap_s = 0.02;  // Largest RGB/depth stamp difference [s].
//     void Visit(OptionVisitor& v) {
//       v.Field("max_gap_s", &max_gap_s, "largest RGB/depth stamp difference [s]");
//     }
//     void Check() const;  // throws InputError naming the bad field
//   };
//
// ReadOptionsFile() maps a YAML file (or a section of one) onto such a struct: an
// unknown or mistyped key is an InputError naming the key, the file and the line.
// OptionsToYaml() writes the effective configuration beside every result.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "util/error.h"

namespace inspectmap {

// Visits every field of an Options struct. Implemented by the YAML reader and writer.
class OptionVisitor {
 public:
  virtual ~OptionVisitor() = default;
  virtual void Field(const char* key, bool* value, const char* doc) = 0;
  virtual void Field(const char* key, int* value, const char* doc) = 0;
  virtual void Field(const char* key, int64_t* value, const char* doc) = 0;
  virtual void Field(const char* key, double* value, const char* doc) = 0;
  virtual void Field(const char* key, std::string* value, const char* doc) = 0;
  virtual void Field(const char* key, std::vector<double>* value, const char* doc) = 0;
  // Nested struct: calls options->Visit(*this) inside section `key`.
  template <typename Options>
  void Section(const char* key, Options* options) {
    if (BeginSection(key)) {
      options->Visit(*this);
      EndSection();
    }
  }

 protected:
  // Returns false if the section is absent (reader) and should be skipped.
  virtual bool BeginSection(const char* key) = 0;
  virtual void EndSection() = 0;
};

// Reads a YAML mapping and tracks which keys were used.
class YamlOptionReader : public OptionVisitor {
 public:
  // `section` selects a top-level key ("" = the whole document). Throws InputError
  // if the file is missing, not YAML, or lacks the section (when required).
  YamlOptionReader(const std::filesystem::path& file, const std::string& section,
                   bool section_required = false);
  // Reads from YAML text (for tests and --set overrides); `origin` names it in errors.
  static std::unique_ptr<YamlOptionReader> FromString(const std::string& yaml,
                                                      const std::string& origin);
  ~YamlOptionReader() override;

  void Field(const char* key, bool* value, const char* doc) override;
  void Field(const char* key, int* value, const char* doc) override;
  void Field(const char* key, int64_t* value, const char* doc) override;
  void Field(const char* key, double* value, const char* doc) override;
  void Field(const char* key, std::string* value, const char* doc) override;
  void Field(const char* key, std::vector<double>* value, const char* doc) override;

  // Throws InputError naming the first key that no field consumed.
  void Finish();

 protected:
  bool BeginSection(const char* key) override;
  void EndSection() override;

 private:
  YamlOptionReader();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes visited fields as YAML with their doc strings as comments.
class YamlOptionWriter : public OptionVisitor {
 public:
  YamlOptionWriter();
  ~YamlOptionWriter() override;
  void Field(const char* key, bool* value, const char* doc) override;
  void Field(const char* key, int* value, const char* doc) override;
  void Field(const char* key, int64_t* value, const char* doc) override;
  void Field(const char* key, double* value, const char* doc) override;
  void Field(const char* key, std::string* value, const char* doc) override;
  void Field(const char* key, std::vector<double>* value, const char* doc) override;
  std::string str() const;

 protected:
  bool BeginSection(const char* key) override;
  void EndSection() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Loads `options` from `file` (section "" = whole document), rejects unknown keys,
// then runs options->Check().
template <typename Options>
void ReadOptionsFile(const std::filesystem::path& file, const std::string& section,
                     Options* options) {
  YamlOptionReader reader(file, section);
  options->Visit(reader);
  reader.Finish();
  options->Check();
}

// The effective configuration as YAML text.
template <typename Options>
std::string OptionsToYaml(const Options& options) {
  Options copy = options;  // Visit() takes a mutable struct.
  YamlOptionWriter writer;
  copy.Visit(writer);
  return writer.str();
}

// `key.sub.key=value` overrides (command-line --set) as nested YAML text; throws
// UsageError for an item without '=' or with an empty key.
std::string OverridesToYaml(const std::vector<std::string>& overrides);

// Applies --set overrides to `options` (unknown keys are errors naming `origin`), then
// runs options->Check().
template <typename Options>
void ApplyOverrides(const std::vector<std::string>& overrides, const std::string& origin,
                    Options* options) {
  if (overrides.empty()) return;
  auto reader = YamlOptionReader::FromString(OverridesToYaml(overrides), origin);
  options->Visit(*reader);
  reader->Finish();
  options->Check();
}

// Helper for Check(): throws InputError("option '<name>' <what>") if !ok.
void CheckOption(bool ok, const char* name, const std::string& what);

}  // namespace inspectmap
