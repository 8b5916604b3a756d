#pragma once
// Names of enum values where they leave the program (database, JSON, command line, file
// layouts): one table per enum, so the name of a value and the parse of a name cannot disagree.

#include <stdexcept>
#include <string>

namespace maskfarm {

template <typename Enum>
struct EnumName {
  Enum value;
  const char* name;
};

template <typename Enum, size_t N>
std::string NameOf(const EnumName<Enum> (&table)[N], Enum value) {
  for (const auto& entry : table) {
    if (entry.value == value) return entry.name;
  }
  return "?";
}

// Throws std::invalid_argument "unknown <what> '<name>' (a, b or c)".
template <typename Enum, size_t N>
Enum ParseName(const EnumName<Enum> (&table)[N], const std::string& name, const std::string& what) {
  std::string choices;
  for (size_t i = 0; i < N; ++i) {
    if (table[i].name == name) return table[i].value;
    choices += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(table[i].name);
  }
  throw std::invalid_argument("unknown " + what + " '" + name + "' (" + choices + ")");
}

}  // namespace maskfarm
