// The cross-check program as a user runs it, on the first cross-check scene: one polygon
// resting on a fixed one carries its weight on either engine, the scene key dem.engine picks
// the engine, and Box2D names what it substitutes.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace
{
nlohmann::json resting(const std::string& engine)
{
  const fs::path out = fs::temp_directory_path() / ("rubble_crosscheck_resting_" + engine);
  fs::remove_all(out);
  const std::string cmd = std::string(RUBBLE_CROSSCHECK_EXE) + " resting " + RUBBLE_EXAMPLES +
                          "/crosscheck/resting.toml --out " + out.string() +
                          " --set dem.engine=" + engine + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  std::ifstream in(out / "crosscheck.json");
  EXPECT_TRUE(in.good()) << "no crosscheck.json in " << out;
  nlohmann::json j;
  if (in.good())
    in >> j;
  fs::remove_all(out);
  return j;
}
} // namespace

TEST(Crosscheck, RestingPolygonCarriesItsWeightOnBothEngines)
{
  // Reason: the requirement for the static contact force; both engines are far
  // inside it once static (see test_box2d_engine and test_polygon_engine).
  constexpr double kStatic = 1e-2;
  for (const std::string engine : {"polygon", "box2d"})
  {
    const nlohmann::json j = resting(engine);
    ASSERT_TRUE(j.contains("support_over_weight")) << engine;
    EXPECT_EQ(j["engine"], engine);
    EXPECT_TRUE(j["static"].get<bool>()) << engine;
    EXPECT_NEAR(j["support_over_weight"].get<double>(), 1.0, kStatic) << engine;
    const auto subs = j["substitutions"];
    if (engine == "polygon")
      EXPECT_TRUE(subs.empty());
    else
    {
      bool damping = false;
      for (const auto& s : subs)
        damping = damping || s.get<std::string>().rfind("effects.local_damping", 0) == 0;
      EXPECT_TRUE(damping) << "the scene declares local damping: Box2D must name its substitute";
    }
  }
}
