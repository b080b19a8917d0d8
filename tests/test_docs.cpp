// The README's scene reference documents every registered plug-in and
// every key it reads: a plug-in is not done without its README row.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "partix/partix_scene.hpp"

namespace partix {
namespace {

std::string readme() {
  std::ifstream in(PARTIX_README);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

template <class P>
void expect_in_readme(const std::string& text, const PluginTable<P>& table) {
  for (const P& p : table.all()) {
    if (p.doc.name == "pull" || p.doc.name == "trap") continue;  // the tests' own plug-ins
    EXPECT_NE(text.find("\"" + p.doc.name + "\""), std::string::npos) << "plug-in " << p.doc.name;
    for (const KeyDoc& k : p.doc.keys)
      EXPECT_NE(text.find("`" + k.key + "`"), std::string::npos) << p.doc.name << ": key " << k.key;
  }
}

TEST(Docs, ReadmeDocumentsEveryPluginAndKey) {
  register_scene_plugins();
  const std::string text = readme();
  ASSERT_FALSE(text.empty());
  const Registry& r = registry();
  expect_in_readme(text, r.kernels);
  expect_in_readme(text, r.generators);
  expect_in_readme(text, r.colliders);
  expect_in_readme(text, r.emit_shapes);
  for (const IntegratorPlugin& p : r.integrators.all())
    EXPECT_NE(text.find("`" + p.doc.name + "`"), std::string::npos) << "integrator " << p.doc.name;
}

}  // namespace
}  // namespace partix
