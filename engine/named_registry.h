#pragma once
// Named functions that files add themselves to at static initialisation (a kernel family's
// registration, a family's conformance cases), read back in name order. The map lives in a
// function-local static, so an adder in another file's static initialiser finds it constructed
// whatever the order the files initialise in.
#include <map>
#include <stdexcept>
#include <string>

namespace hg {

// Tag: one list per use; `what` names an entry in the duplicate error ("kernel family").
template <class Fn, class Tag>
struct NamedRegistry {
  static std::map<std::string, Fn>& entries() {
    static std::map<std::string, Fn> list;
    return list;
  }
  static bool add(const char* name, Fn fn, const char* what) {
    if (!entries().emplace(name, fn).second) throw std::logic_error(std::string(what) + " " + name + " registered twice");
    return true;
  }
};

}  // namespace hg
