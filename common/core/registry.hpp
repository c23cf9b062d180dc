// A registry of named extensions (slave controllers, master controllers, link
// layers): one table per kind, written in one registration file, from which
// every command line, experiment file, report and recording reader takes its
// names (docs/architecture.md, "Registries"). An unknown name is an error that
// lists the registered ones.
#pragma once

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ffteleop {

// Entry must have `std::string_view name` and `std::string_view description`.
template <class Entry>
class Registry {
 public:
  // `kind` names what is registered, for messages ("controller").
  constexpr Registry(std::string_view kind, std::span<const Entry> entries)
      : kind_(kind), entries_(entries) {}

  std::span<const Entry> entries() const { return entries_; }
  std::string_view kind() const { return kind_; }

  const Entry* find(std::string_view name) const {
    for (const Entry& e : entries_) {
      if (e.name == name) return &e;
    }
    return nullptr;
  }

  // The entry, or std::invalid_argument naming the registered ones.
  const Entry& at(std::string_view name) const {
    if (const Entry* e = find(name)) return *e;
    throw std::invalid_argument(unknown_name_message(name));
  }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    out.reserve(entries_.size());
    for (const Entry& e : entries_) out.emplace_back(e.name);
    return out;
  }

  // "a, b, c"
  std::string joined_names(std::string_view separator = ", ") const {
    std::string out;
    for (const Entry& e : entries_) {
      if (!out.empty()) out += separator;
      out += e.name;
    }
    return out;
  }

  std::string unknown_name_message(std::string_view name) const {
    return "unknown " + std::string(kind_) + " '" + std::string(name) +
           "' (registered: " + joined_names() + ")";
  }

 private:
  std::string_view kind_;
  std::span<const Entry> entries_;
};

}  // namespace ffteleop
