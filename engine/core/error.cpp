#include "partix/core/error.hpp"

namespace partix {

NonFiniteError::NonFiniteError(std::int64_t step_, std::uint64_t id_, std::string attribute_, const std::string& hint)
    : Error("non-finite state at step " + std::to_string(step_) + ": particle id " + std::to_string(id_) +
            ", attribute " + attribute_ + hint),
      step(step_),
      id(id_),
      attribute(std::move(attribute_)) {}

}  // namespace partix
