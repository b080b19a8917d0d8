#pragma once
/// \file
/// Errors are data: one hierarchy under partix::Error, each kind carrying
/// what a user (or a host deciding whether to retry) needs to find the cause.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace partix {

/// Everything partix throws on purpose derives from this, so a host can
/// catch one type and still tell the kinds apart.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad scene input. The message already holds "file:line:col: key 'a.b': ...".
class SceneError : public Error {
 public:
  using Error::Error;
};

/// The state turned non-finite. Names the step, particle id and attribute.
/// System::step() leaves the last good state in place when it throws this.
class NonFiniteError : public Error {
 public:
  NonFiniteError(std::int64_t step, std::uint64_t id, std::string attribute, const std::string& hint = {});
  std::int64_t step;
  std::uint64_t id;
  std::string attribute;
};

/// A solver could not advance the state: an adaptive step size underflowed,
/// or an implicit method's Newton iteration or linear solve failed. The
/// message names the step, the method and what to change. System::step()
/// leaves the last good state in place when it throws this.
class SolverError : public Error {
 public:
  using Error::Error;
};

/// A step that succeeded here was rolled back because it failed in another
/// process of the same run (System::set_commit_vote; MPI ranks).
class StepVetoed : public Error {
 public:
  /// kind: what the other process threw (StepVote: 1 non-finite state,
  /// 2 solver failure, 3 anything else); rank: the first that failed.
  StepVetoed(int kind_, int rank_)
      : Error("failed on MPI rank " + std::to_string(rank_) + " (its error is in its output)"),
        kind(kind_),
        rank(rank_) {}
  int kind;
  int rank;
};

/// An output (diagnostics, snapshot, checkpoint) could not be written. The
/// message names the file.
class OutputError : public Error {
 public:
  using Error::Error;
};

}  // namespace partix
