#include "partix/system/profile.hpp"

namespace partix {

void Profile::record(std::string_view name, double seconds) {
  for (Entry& e : entries_) {
    if (e.name == name) {
      ++e.calls;
      e.total_s += seconds;
      return;
    }
  }
  entries_.push_back({std::string(name), 1, seconds});
}

const Profile::Entry* Profile::find(std::string_view name) const {
  for (const Entry& e : entries_)
    if (e.name == name) return &e;
  return nullptr;
}

}  // namespace partix
