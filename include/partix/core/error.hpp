#pragma once
// Errors are data: each kind carries what a user needs to find the cause.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace partix {

// Bad scene input. The message already holds "file:line: key 'a.b': ...".
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The state turned non-finite. Names the step, particle id and attribute.
class NonFiniteError : public std::runtime_error {
 public:
  NonFiniteError(std::int64_t step, std::uint64_t id, std::string attribute);
  std::int64_t step;
  std::uint64_t id;
  std::string attribute;
};

// A solver could not advance the state: an adaptive step size underflowed,
// or an implicit method's Newton iteration or linear solve failed. The
// message names the step, the method and what to change.
class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace partix
