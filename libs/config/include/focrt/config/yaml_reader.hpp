// YamlReader: the loading archive of the schema visitor. It walks a config struct's serialize() over a
// yaml-cpp node tree, converts and range-checks every value, and records every problem in Diagnostics with
// the file, line, column and key path — wrong types, out-of-range values, missing required keys, unknown
// keys (listing the known ones), duplicate keys — instead of stopping at the first. It also remembers where
// each key path was found (locations()) so cross-field checks can point at the right line. Not RT.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "focrt/config/firmware_schema.hpp"
#include "focrt/config/number_text.hpp"
#include "focrt/config/schema.hpp"

namespace focrt::config {

namespace detail {
template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};
template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsStringMap : std::false_type {};
template <class T>
struct IsStringMap<std::map<std::string, T>> : std::true_type {};
template <class T>
struct IsArray : std::false_type {};
template <class T, std::size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};

// Any archive: used only to ask "does T have a serialize() visitor?".
struct AnyArchive {
  template <class F>
  void visit(std::string_view, F*, const Schema&) {}
};
template <class T>
concept HasSerialize = requires(T& t, AnyArchive* a) {
  t.serialize(a);
};
}  // namespace detail

class YamlReader {
 public:
  YamlReader(std::string file, Diagnostics& diagnostics) : file_(std::move(file)), diag_(diagnostics) {}

  // Reads `node` (a mapping) into `s` at key path `path`.
  template <class S>
  void read_struct(const YAML::Node& node, const std::string& path, S& s) {
    if (!node.IsMap()) {
      error(node, path, "expected a mapping of keys, got " + describe(node));
      return;
    }
    const YAML::Node* saved_node = node_;
    std::string saved_path = path_;
    std::vector<std::string> saved_known = std::move(known_);
    node_ = &node;
    path_ = path;
    known_.clear();
    s.serialize(this);
    check_keys(node, path, known_);
    node_ = saved_node;
    path_ = std::move(saved_path);
    known_ = std::move(saved_known);
  }

  // Called by serialize(): one field.
  template <class T>
  void visit(std::string_view name, T* field, const Schema& schema) {
    known_.emplace_back(name);
    const std::string path = join(path_, name);
    const YAML::Node& parent = *node_;
    const YAML::Node child = parent[std::string(name)];
    if (!child.IsDefined()) {
      if (schema.required) error(parent, path, "missing required key '" + std::string(name) + "'");
      return;
    }
    locations_[path] = location(child);
    read_value(child, path, *field, schema);
  }

  const std::map<std::string, Location>& locations() const { return locations_; }
  Location location_of(const std::string& path) const {
    auto it = locations_.find(path);
    return it == locations_.end() ? Location{file_, 0, 0} : it->second;
  }
  Location location(const YAML::Node& node) const {
    const YAML::Mark m = node.Mark();
    return Location{file_, m.line + 1, m.column + 1};
  }
  void error(const YAML::Node& node, const std::string& path, std::string message) {
    diag_.add(location(node), path, std::move(message));
  }

 private:
  static std::string join(const std::string& base, std::string_view name) {
    if (base.empty()) return std::string(name);
    return base + "." + std::string(name);
  }

  // Whether `v` is one of the schema's choices (any value is, when it lists none); `list` gets the choices,
  // comma-separated, for the error message.
  static bool is_choice(std::string_view v, const Schema& s, std::string& list) {
    bool ok = s.choices.empty();
    for (std::string_view c : s.choices) {
      ok = ok || c == v;
      list += (list.empty() ? "" : ", ") + std::string(c);
    }
    return ok;
  }

  static std::string describe(const YAML::Node& n) {
    switch (n.Type()) {
      case YAML::NodeType::Null:
        return "nothing (null)";
      case YAML::NodeType::Sequence:
        return "a sequence";
      case YAML::NodeType::Map:
        return "a mapping";
      case YAML::NodeType::Scalar:
        return "\"" + n.Scalar() + "\"";
      default:
        return "an undefined value";
    }
  }

  void check_range(const YAML::Node& n, const std::string& path, double v, const Schema& s) {
    const std::string unit = s.unit.empty() ? "" : " " + std::string(s.unit);
    if (s.min && v < *s.min) {
      error(n, path, number_text(v) + unit + " is below the minimum " + number_text(*s.min) + unit);
    } else if (s.max && v > *s.max) {
      error(n, path, number_text(v) + unit + " is above the maximum " + number_text(*s.max) + unit);
    }
  }

  bool expect_scalar(const YAML::Node& n, const std::string& path, std::string_view what) {
    if (n.IsScalar()) return true;
    error(n, path, "expected " + std::string(what) + ", got " + describe(n));
    return false;
  }

  void check_keys(const YAML::Node& node, const std::string& path, const std::vector<std::string>& known) {
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.Scalar();
      const std::string key_path = join(path, key);
      if (!seen.insert(key).second) {
        error(it->first, key_path, "duplicate key '" + key + "'");
        continue;
      }
      bool is_known = false;
      for (const std::string& k : known) is_known = is_known || k == key;
      if (!is_known) {
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        error(it->first, key_path, "unknown key '" + key + "' (known keys here: " + list + ")");
      }
    }
  }

  // --- scalars -------------------------------------------------------------------------------------------
  void read_value(const YAML::Node& n, const std::string& path, bool& out, const Schema&) {
    if (!expect_scalar(n, path, "true or false")) return;
    bool v = false;
    if (n.Tag() == "!" || !YAML::convert<bool>::decode(n, v)) {
      error(n, path, "expected true or false, got \"" + n.Scalar() + "\"");
      return;
    }
    out = v;
  }

  template <class I>
  requires(std::is_integral_v<I> && !std::is_same_v<I, bool>) void read_value(const YAML::Node& n,
                                                                              const std::string& path, I& out,
                                                                              const Schema& s) {
    if (!expect_scalar(n, path, "an integer")) return;
    long long v = 0;
    if (n.Tag() == "!" || !YAML::convert<long long>::decode(n, v)) {
      error(n, path, "expected an integer, got \"" + n.Scalar() + "\"");
      return;
    }
    if (v < static_cast<long long>(std::numeric_limits<I>::min()) ||
        (v > 0 && static_cast<unsigned long long>(v) >
                      static_cast<unsigned long long>(std::numeric_limits<I>::max()))) {
      error(n, path, std::to_string(v) + " does not fit this field");
      return;
    }
    const std::size_t before = diag_.problems().size();
    check_range(n, path, static_cast<double>(v), s);
    if (diag_.problems().size() == before) out = static_cast<I>(v);
  }

  void read_value(const YAML::Node& n, const std::string& path, double& out, const Schema& s) {
    if (!expect_scalar(n, path, "a number")) return;
    double v = 0.0;
    if (n.Tag() == "!" || !YAML::convert<double>::decode(n, v)) {
      error(n, path, "expected a number, got \"" + n.Scalar() + "\"");
      return;
    }
    if (std::isnan(v)) {
      error(n, path, "expected a number, got NaN");
      return;
    }
    const std::size_t before = diag_.problems().size();
    check_range(n, path, v, s);
    if (diag_.problems().size() == before) out = v;
  }

  void read_value(const YAML::Node& n, const std::string& path, std::string& out, const Schema& s) {
    if (!expect_scalar(n, path, "a string")) return;
    const std::string v = n.Scalar();
    std::string list;
    if (!is_choice(v, s, list)) {
      error(n, path, "\"" + v + "\" is not one of: " + list);
      return;
    }
    out = v;
  }

  template <class E>
  requires std::is_enum_v<E>
  void read_value(const YAML::Node& n, const std::string& path, E& out, const Schema&) {
    if (!expect_scalar(n, path, "one of: " + enum_choices<E>())) return;
    const auto v = enum_from_name<E>(n.Scalar());
    if (!v) {
      error(n, path, "\"" + n.Scalar() + "\" is not one of: " + enum_choices<E>());
      return;
    }
    out = *v;
  }

  // --- containers ----------------------------------------------------------------------------------------
  template <class T>
  void read_value(const YAML::Node& n, const std::string& path, std::optional<T>& out, const Schema& s) {
    if (n.IsNull()) {
      out.reset();
      return;
    }
    T v{};
    const std::size_t before = diag_.problems().size();
    read_value(n, path, v, s);
    if (diag_.problems().size() == before) out = v;
  }

  template <class T, std::size_t N>
  void read_value(const YAML::Node& n, const std::string& path, std::array<T, N>& out, const Schema& s) {
    if (!n.IsSequence() || n.size() != N) {
      error(n, path,
            "expected a sequence of " + std::to_string(N) + " values, got " +
                (n.IsSequence() ? std::to_string(n.size()) + " values" : describe(n)));
      return;
    }
    for (std::size_t i = 0; i < N; ++i) {
      const std::string p = path + "[" + std::to_string(i) + "]";
      locations_[p] = location(n[i]);
      read_value(n[i], p, out[i], s);
    }
  }

  template <class T>
  void read_value(const YAML::Node& n, const std::string& path, std::vector<T>& out, const Schema& s) {
    if (!n.IsSequence()) {
      error(n, path, "expected a sequence, got " + describe(n));
      return;
    }
    const double count = static_cast<double>(n.size());
    if (s.min && count < *s.min) {
      error(n, path, "expected at least " + number_text(*s.min) + " entries, got " + number_text(count));
    }
    if (s.max && count > *s.max) {
      error(n, path, "expected at most " + number_text(*s.max) + " entries, got " + number_text(count));
    }
    out.clear();
    out.resize(n.size());
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string p = path + "[" + std::to_string(i) + "]";
      locations_[p] = location(n[i]);
      if constexpr (detail::HasSerialize<T>) {
        read_struct(n[i], p, out[i]);
      } else {
        read_value(n[i], p, out[i],
                   Schema{s.description, s.unit, std::nullopt, std::nullopt, false, s.choices});
      }
    }
  }

  // Map from a string key (validated against schema.choices when given) to a struct or a value.
  template <class T>
  void read_value(const YAML::Node& n, const std::string& path, std::map<std::string, T>& out,
                  const Schema& s) {
    if (!n.IsMap()) {
      error(n, path, "expected a mapping, got " + describe(n));
      return;
    }
    out.clear();
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string key = it->first.Scalar();
      const std::string p = join(path, key);
      std::string list;
      if (!is_choice(key, s, list)) {
        error(it->first, p, "unknown key '" + key + "' (known keys here: " + list + ")");
        continue;
      }
      if (out.count(key)) {
        error(it->first, p, "duplicate key '" + key + "'");
        continue;
      }
      locations_[p] = location(it->second);
      T v{};
      if constexpr (detail::HasSerialize<T>) {
        read_struct(it->second, p, v);
      } else {
        read_value(it->second, p, v, s);
      }
      out.emplace(key, std::move(v));
    }
  }

  // Firmware keys: names from the firmware's schema (kFirmwareKeys), each value one the firmware accepts.
  void read_value(const YAML::Node& n, const std::string& path, FirmwareConfig& out, const Schema&) {
    if (!n.IsMap()) {
      error(n, path, "expected a mapping of firmware keys to numbers, got " + describe(n));
      return;
    }
    out = FirmwareConfig{};
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string key = it->first.Scalar();
      const std::string p = path + "." + key;
      const std::size_t index = firmware_key_index(key);
      if (index == kFirmwareKeyCount) {
        error(it->first, p,
              "unknown firmware key '" + key + "' (the firmware's keys: docs/firmware.md, Configuration)");
        continue;
      }
      const FirmwareKey& fk = kFirmwareKeys[index];
      if (out.sets(index)) {
        error(it->first, p, "duplicate key '" + key + "'");
        continue;
      }
      locations_[p] = location(it->second);
      const YAML::Node v = it->second;
      if (!expect_scalar(v, p, "a number")) continue;
      double d = 0.0;
      bool b = false;
      if (fk.type == FirmwareKeyType::kBool && YAML::convert<bool>::decode(v, b) && v.Tag() != "!") {
        d = b ? 1.0 : 0.0;
      } else if (v.Tag() == "!" || !YAML::convert<double>::decode(v, d)) {
        error(v, p, "expected a number, got \"" + v.Scalar() + "\"");
        continue;
      }
      if (std::isnan(d) && !fk.nan_allowed) {
        error(v, p, "NaN is not allowed for this key");
        continue;
      }
      // Whole numbers as the firmware judges them: in the float32 it parses the value into.
      const float f = static_cast<float>(d);
      if (fk.type == FirmwareKeyType::kBool && f != 0.0f && f != 1.0f) {
        error(v, p, "expected true or false (or 0, 1), got " + v.Scalar());
        continue;
      }
      if (fk.type == FirmwareKeyType::kInteger && !std::isnan(d) && f != std::floor(f)) {
        error(v, p, "expected a whole number, got " + v.Scalar());
        continue;
      }
      if (!firmware_accepts(fk, d) && fk.min_or_max_only) {
        error(v, p,
              number_text(d) + " does not work: the firmware takes " +
                  number_text(static_cast<double>(fk.min)) + " or " +
                  number_text(static_cast<double>(fk.max)));
        continue;
      }
      if (!firmware_accepts(fk, d)) {
        const std::string unit = fk.unit.empty() ? "" : " " + std::string(fk.unit);
        const double max = static_cast<double>(fk.max);
        error(v, p,
              number_text(d) + unit + " is outside " + number_text(static_cast<double>(fk.min)) + " .. " +
                  (std::isinf(max) ? std::string("inf") : number_text(max)) + unit);
        continue;
      }
      out.set(index, d);
    }
  }

  template <class S>
  requires detail::HasSerialize<S>
  void read_value(const YAML::Node& n, const std::string& path, S& out, const Schema&) {
    read_struct(n, path, out);
  }

  std::string file_;
  Diagnostics& diag_;
  const YAML::Node* node_ = nullptr;
  std::string path_;
  std::vector<std::string> known_;
  std::map<std::string, Location> locations_;
};

}  // namespace focrt::config
