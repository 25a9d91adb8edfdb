// SchemaDoc: the documentation archive of the schema visitor. Walking a default-constructed config struct,
// it lists every key path with its type, default, range, unit and description, so the reference table in
// docs/host-runtime.md comes from the same declarations the loader uses. Not RT.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "focrt/config/firmware_schema.hpp"
#include "focrt/config/number_text.hpp"
#include "focrt/config/schema.hpp"
#include "focrt/config/yaml_reader.hpp"

namespace focrt::config {

struct SchemaRow {
  std::string path;  // motors[].gear_ratio, processes.<name>.priority
  std::string type;
  std::string default_value;
  std::string range;
  std::string unit;
  bool required = false;
  std::string description;
};

class SchemaDoc {
 public:
  template <class S>
  void document(S& s, const std::string& path = "") {
    std::string saved = path_;
    path_ = path;
    s.serialize(this);
    path_ = saved;
  }

  template <class T>
  void visit(std::string_view name, T* field, const Schema& schema) {
    const std::string path = path_.empty() ? std::string(name) : path_ + "." + std::string(name);
    describe(path, *field, schema);
  }

  const std::vector<SchemaRow>& rows() const { return rows_; }

  // A Markdown table of every row.
  std::string markdown() const {
    std::ostringstream os;
    os << "| key | type | default | range | unit | description |\n|---|---|---|---|---|---|\n";
    for (const SchemaRow& r : rows_) {
      os << "| `" << r.path << "` | " << r.type << " | " << (r.required ? "**required**" : r.default_value)
         << " | " << r.range << " | " << r.unit << " | " << r.description << " |\n";
    }
    return os.str();
  }

 private:
  static std::string range_text(const Schema& s) {
    if (!s.choices.empty()) {
      std::string c;
      for (std::string_view x : s.choices) c += (c.empty() ? "" : ", ") + std::string(x);
      return c;
    }
    if (s.min && s.max) return number_text(*s.min) + " .. " + number_text(*s.max);
    if (s.min) return ">= " + number_text(*s.min);
    if (s.max) return "<= " + number_text(*s.max);
    return "";
  }
  void add(const std::string& path, std::string type, std::string def, const Schema& s,
           std::string range = "") {
    rows_.push_back(SchemaRow{path, std::move(type), std::move(def), range.empty() ? range_text(s) : range,
                              std::string(s.unit), s.required, std::string(s.description)});
  }

  void describe(const std::string& p, bool& v, const Schema& s) { add(p, "bool", v ? "true" : "false", s); }
  template <class I>
  requires(std::is_integral_v<I> && !std::is_same_v<I, bool>) void describe(const std::string& p, I& v,
                                                                            const Schema& s) {
    add(p, "integer", std::to_string(v), s);
  }
  void describe(const std::string& p, double& v, const Schema& s) { add(p, "number", number_text(v), s); }
  void describe(const std::string& p, std::string& v, const Schema& s) {
    add(p, "string", v.empty() ? "\"\"" : "\"" + v + "\"", s);
  }
  template <class E>
  requires std::is_enum_v<E>
  void describe(const std::string& p, E& v, const Schema& s) {
    add(p, "enum", std::string(enum_name(v)), s, enum_choices<E>());
  }
  template <class T>
  void describe(const std::string& p, std::optional<T>& v, const Schema& s) {
    T inner = v ? *v : T{};
    const std::size_t at = rows_.size();
    describe(p, inner, s);
    if (!v && rows_.size() > at) rows_[at].default_value = "(unset)";
    if (rows_.size() > at) rows_[at].type = "optional " + rows_[at].type;
  }
  template <class T, std::size_t N>
  void describe(const std::string& p, std::array<T, N>& v, const Schema& s) {
    std::string def = "[";
    for (std::size_t i = 0; i < N; ++i) def += (i ? ", " : "") + number_text(static_cast<double>(v[i]));
    add(p, "[number × " + std::to_string(N) + "]", def + "]", s);
  }
  template <class T>
  void describe(const std::string& p, std::vector<T>& v, const Schema& s) {
    if constexpr (detail::HasSerialize<T>) {
      add(p, "sequence of mappings", std::to_string(v.size()) + " entries", s,
          s.min || s.max ? "entries: " + range_text(s) : "");
      T element{};
      document(element, p + "[]");
    } else {
      add(p, "sequence", "[]", s);
    }
  }
  template <class T>
  void describe(const std::string& p, std::map<std::string, T>& v, const Schema& s) {
    add(p, "mapping", v.empty() ? "{}" : std::to_string(v.size()) + " entries", s,
        s.choices.empty() ? "" : "keys: " + range_text(s));
    if constexpr (detail::HasSerialize<T>) {
      T element{};
      document(element, p + ".<name>");
    }
  }
  void describe(const std::string& p, FirmwareConfig&, const Schema& s) {
    add(p, "mapping firmware key → number", "{}", s, "the firmware's keys (docs/firmware.md)");
  }
  template <class S>
  requires detail::HasSerialize<S>
  void describe(const std::string& p, S& v, const Schema&) { document(v, p); }

  std::string path_;
  std::vector<SchemaRow> rows_;
};

}  // namespace focrt::config
