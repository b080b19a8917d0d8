#pragma once
// A checkpoint taken after `advance` and resumed in a fresh system must
// continue with the same bits as the run that never stopped.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "cli_util.hpp"
#include "partix/io/checkpoint.hpp"
#include "partix/partix_scene.hpp"
#include "test_util.hpp"

namespace partix::test {

inline void expect_resumes_bit_for_bit(const SceneDesc& s, const std::string& file, int steps_after,
                                       const std::function<void(System&)>& advance) {
  auto straight = build_system(s);
  advance(*straight);
  const std::string path = scratch(file).string();
  write_checkpoint(*straight, {}, path);
  for (int k = 0; k < steps_after; ++k) straight->step();
  auto resumed = build_system(s);
  read_checkpoint(*resumed, path);
  for (int k = 0; k < steps_after; ++k) resumed->step();
  EXPECT_EQ(state_hash(straight->store()), state_hash(resumed->store()));
  EXPECT_EQ(straight->time(), resumed->time());
}

inline void expect_resumes_bit_for_bit(const SceneDesc& s, const std::string& file, int steps = 40) {
  expect_resumes_bit_for_bit(s, file, steps, [steps](System& sys) {
    for (int k = 0; k < steps; ++k) sys.step();
  });
}

}  // namespace partix::test
