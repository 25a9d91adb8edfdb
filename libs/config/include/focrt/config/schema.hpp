// The schema vocabulary of focrt's YAML configuration: every field of every config struct is declared once,
// in the struct's `template <class A> void serialize(A* a)` visitor, as
//     a->visit("gear_ratio", &gear_ratio, Schema{.description = "...", .unit = "", .min = 0.01, .max =
//     1000});
// and that single list drives loading and validation (YamlReader), documentation (SchemaDoc) and anything
// else that needs the fields. The default is the field's in-class initializer. Enums name their YAML
// spellings through EnumNames<E>. Diagnostics collects every problem found, each with file, line, column and
// the key path, so a bad deployment is reported completely at once. Never used on RT paths.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace focrt::config {

struct Schema {
  std::string_view description;
  std::string_view unit = "";
  std::optional<double> min = std::nullopt;  // inclusive numeric range (numbers, and sizes of sequences)
  std::optional<double> max = std::nullopt;
  bool required = false;  // absent key is an error (otherwise the in-class default stays)
  std::span<const std::string_view> choices = {};  // allowed strings (string fields, map keys)
};

// Specialise for every enum used in a config struct:
//   template <> struct EnumNames<BusType> { static constexpr std::array<std::pair<BusType, std::string_view>,
//   2> kNames{{{BusType::kSim, "sim"}, {BusType::kSocketcan, "socketcan"}}}; };
template <class E>
struct EnumNames;

template <class E>
std::string_view enum_name(E value) {
  for (const auto& [v, n] : EnumNames<E>::kNames) {
    if (v == value) return n;
  }
  return "?";
}

template <class E>
std::optional<E> enum_from_name(std::string_view name) {
  for (const auto& [v, n] : EnumNames<E>::kNames) {
    if (n == name) return v;
  }
  return std::nullopt;
}

template <class E>
std::string enum_choices() {
  std::string s;
  for (const auto& [v, n] : EnumNames<E>::kNames) {
    if (!s.empty()) s += ", ";
    s += n;
  }
  return s;
}

// Where a value came from: 1-based line and column in `file` (0 when unknown).
struct Location {
  std::string file;
  int line = 0;
  int column = 0;
};

struct Problem {
  Location where;
  std::string path;  // key path, e.g. motors[1].gear_ratio
  std::string message;
  // "config/sim_leg.yaml:12:5: motors[1].gear_ratio: expected a number, got "abc""
  std::string to_string() const;
};

class Diagnostics {
 public:
  void add(Location where, std::string path, std::string message) {
    problems_.push_back(Problem{std::move(where), std::move(path), std::move(message)});
  }
  bool empty() const { return problems_.empty(); }
  const std::vector<Problem>& problems() const { return problems_; }
  // Every problem, one per line, in file order.
  std::string report() const;

 private:
  std::vector<Problem> problems_;
};

}  // namespace focrt::config
