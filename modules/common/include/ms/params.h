// YAML parameters with errors that name the file, line and key.
#pragma once

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace ms {

class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A view on a YAML node that remembers the file it came from and its key path.
class Params {
 public:
  Params() = default;
  /// Loads a file; throws ParamError("FILE: cannot open" / "FILE:LINE:COL: parse error").
  static Params load(const std::string& file);
  /// Parses text; `name` stands for the file in messages.
  static Params parse(const std::string& text, const std::string& name = "<string>");

  bool has(const std::string& key) const;
  bool isMap() const { return node_.IsMap(); }
  bool isSequence() const { return node_.IsSequence(); }
  bool isNull() const { return !node_ || node_.IsNull(); }
  std::size_t size() const { return node_.size(); }

  /// Required value; throws ParamError naming file, line and key when missing or of the
  /// wrong type. Numbers must be finite.
  template <class T>
  T get(const std::string& key) const;
  /// Optional value: the default when missing; a present value of the wrong type throws.
  template <class T>
  T get(const std::string& key, const T& def) const;
  /// This node's own value.
  template <class T>
  T as() const;

  Params operator[](const std::string& key) const;  // throws if missing
  Params at(std::size_t i) const;
  std::vector<Params> items(const std::string& key) const;  // a sequence; [] if missing
  std::vector<std::string> keys() const;

  /// Throws if the map has a key not in `allowed` (catches typos in scenario files).
  void requireOnly(const std::vector<std::string>& allowed) const;

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  int line() const;  // 1-based, 0 when unknown
  const YAML::Node& node() const { return node_; }
  /// "FILE:LINE: key 'PATH'" prefix for error messages about this node.
  std::string where(const std::string& key = "") const;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  Params(YAML::Node n, std::string file, std::string path)
      : node_(std::move(n)), file_(std::move(file)), path_(std::move(path)) {}
  YAML::Node child(const std::string& key) const;
  std::string childPath(const std::string& key) const;
  YAML::Node node_;
  std::string file_;
  std::string path_;
};

}  // namespace ms
