// Scene files: units, defaults, overrides, and every class of error with its location.
#include "rubble/error.h"
#include "rubble/io/scene_reader.h"

#include <cstdio>
#include <gtest/gtest.h>
#include <string>
#include <utility>
#include <vector>

using rubble::Error;
using rubble::SceneDef;
using rubble::io::read_scene_string;

namespace
{
/// Reads `text` as "s.toml" and returns the error it must raise.
Error error_of(const std::string& text, const std::vector<std::string>& overrides = {})
{
  try
  {
    read_scene_string(text, "s.toml", overrides);
  }
  catch (const Error& e)
  {
    return e;
  }
  ADD_FAILURE() << "no error for scene:\n" << text;
  return Error("none");
}

const std::string kStaged = R"([boundary]
type = "rubber_ring"
[[stage]]
type = "relax"
[[stage]]
type = "hydrostatic"
pressure_mpa = 2
)";
} // namespace

TEST(SceneReader, AnEmptyOrCommentOnlySceneIsRefused)
{
  for (const char* text : {"", "\n\n", "# only a comment\n  # and another\n"})
  {
    try
    {
      read_scene_string(text, "s.toml");
      ADD_FAILURE() << "accepted: '" << text << "'";
    }
    catch (const Error& e)
    {
      EXPECT_EQ(e.where(), "s.toml:1:1");
      EXPECT_NE(e.problem().find("empty"), std::string::npos) << e.problem();
    }
  }
}

TEST(SceneReader, AControlCharacterIsRefusedAtItsPosition)
{
  // Found by scripts/fuzz: toml++ 3.3 asserts on a control character where a key starts.
  try
  {
    read_scene_string(std::string("seed = 1\n[[\v\0terial]]\n", 22), "s.toml");
    ADD_FAILURE() << "accepted";
  }
  catch (const Error& e)
  {
    EXPECT_EQ(e.where(), "s.toml:2:3");
    EXPECT_NE(e.problem().find("control character (U+000B)"), std::string::npos) << e.problem();
  }
}

TEST(SceneReader, AnInvalidEscapeIsRefusedAtItsBackslash)
{
  // Found by the fuzz stage of CI: toml++ 3.3 reaches __builtin_unreachable when a backslash
  // in a basic string is followed by U+00A7 (it looks for the whitespace of a line-ending
  // backslash). TOML has no such escape.
  for (const char* text : {"title = \"paper\\\u00a7 3\"\n", "title = \"\"\"a\nb\\\u00a7\"\"\"\n",
                           "title = \"a\\q\"\n"})
  {
    try
    {
      read_scene_string(text, "s.toml");
      ADD_FAILURE() << "accepted: " << text;
    }
    catch (const Error& e)
    {
      EXPECT_NE(e.problem().find("invalid escape"), std::string::npos) << e.problem();
      EXPECT_EQ(e.where().rfind("s.toml:", 0), 0u) << e.where();
    }
  }
  EXPECT_EQ(read_scene_string("title = \"tab\\there \\u00a7 \\\\ \\\" q\"\n", "s.toml").title,
            "tab\there \u00a7 \\ \" q");
  EXPECT_EQ(read_scene_string("title = \"\"\"a \\\n  b\"\"\"\n", "s.toml").title, "a b");
}

TEST(SceneReader, AQuoteInsideABareWordIsRefusedAtTheQuote)
{
  // Found by the fuzz stage of CI (tests/fuzz/corpus/scene/scene_toml_unreachable_2.toml):
  // toml++ 3.3 reads past its error at "0r" as code, where this reader's character check had
  // taken "'s..." for a literal string, and reaches __builtin_unreachable on U+00A7.
  for (const char* text :
       {"issoficient = 0r's\"\u00a72ygon D =) 100 mm\n", "seed = 1\"\u00a7\"\n", "see'd' = 1\n"})
  {
    try
    {
      read_scene_string(text, "s.toml");
      ADD_FAILURE() << "accepted: " << text;
    }
    catch (const Error& e)
    {
      EXPECT_NE(e.problem().find("a quote inside a bare word"), std::string::npos) << e.problem();
      EXPECT_EQ(e.where().rfind("s.toml:", 0), 0u) << e.where();
    }
  }
  // Quotes that TOML allows stay allowed: after '=', '[', ',', '.' and spaces.
  const SceneDef s = read_scene_string(
      "title = 'a'\n[[material]]\nname='b'\n[particles]\nmaterial=\"b\"\n", "s.toml");
  EXPECT_EQ(s.title, "a");
  EXPECT_EQ(s.materials.at(0).name, "b");
  // A multi-line string may end in one or two quotes of its own (""""): the string closes
  // at the last three, and what follows is code again (found by review).
  EXPECT_EQ(read_scene_string("title = \"\"\"a\"\"\"\" # say \"hi\"\n", "s.toml").title, "a\"");
  EXPECT_EQ(read_scene_string("title = '''a''''' # it's Bob's\n", "s.toml").title, "a''");
}

TEST(SceneReader, ANonAsciiCharacterOutsideStringsIsRefusedAndInsideThemKept)
{
  // Found by scripts/fuzz: toml++ 3.3 reaches __builtin_unreachable on U+00A7 where it
  // looks for whitespace.
  try
  {
    read_scene_string("seed = 1\nunbalanced_force_\u00a74 = 1\n", "s.toml");
    ADD_FAILURE() << "accepted";
  }
  catch (const Error& e)
  {
    EXPECT_EQ(e.where(), "s.toml:2:18");
    EXPECT_NE(e.problem().find("non-ASCII"), std::string::npos) << e.problem();
  }
  // In strings (basic, literal, multi-line, with escaped quotes) and comments it is text.
  const SceneDef s = read_scene_string("# \u00a7 \u00e9\ntitle = \"a \\\" \u00a7 \\\\\" # \u00e9\n"
                                       "[[material]]\nname = '\u00e9'\n"
                                       "[particles]\nmaterial = '\u00e9'\n",
                                       "s.toml");
  EXPECT_EQ(s.title, "a \" \u00a7 \\");
  EXPECT_EQ(s.materials.at(0).name, "\u00e9");
  const SceneDef m = read_scene_string("title = \"\"\"\u00a7 \"\" \u00e9\n\u00a7\"\"\"\n"
                                       "seed = 2 # \u00a7\n",
                                       "s.toml");
  EXPECT_EQ(m.seed, 2u);
}

TEST(SceneReader, AMinimalSceneGivesTheStructDefaults)
{
  const SceneDef s = read_scene_string("title = \"\"\n", "s.toml");
  const SceneDef d;
  EXPECT_EQ(s.seed, d.seed);
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].ucs, d.materials[0].ucs);
  EXPECT_EQ(s.dem.engine, d.dem.engine);
  EXPECT_EQ(s.dem.time_step_safety, d.dem.time_step_safety);
  EXPECT_EQ(s.particles.count, d.particles.count);
  EXPECT_TRUE(s.stages.empty());
  // Nothing is declared, so no effect is built.
  EXPECT_FALSE(s.effects.gravity || s.effects.friction || s.effects.local_damping ||
               s.effects.viscous_damping || s.effects.breakage);
}

TEST(SceneReader, UnitsInKeyNamesAreConvertedToSI)
{
  const SceneDef s = read_scene_string(R"(
[[material]]
name = "granite"
ucs_mpa = 170.3
youngs_modulus_gpa = 51
density_kg_m3 = 2650
[particles]
material = "granite"
region_diameter_m = 2.5
[[particles.grading]]
diameter_mm = 10
passing_percent = 0
[[particles.grading]]
diameter_mm = 20
passing_percent = 100
[dem]
thickness_m = 0.5
[boundary]
type = "servo_walls"
[[stage]]
type = "biaxial_shear"
confining_pressure_mpa = 2
max_axial_strain_percent = 18
)",
                                       "s.toml");
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_DOUBLE_EQ(s.materials[0].ucs, 170.3e6);
  EXPECT_DOUBLE_EQ(s.materials[0].youngs_modulus, 51e9);
  EXPECT_DOUBLE_EQ(s.materials[0].density, 2650.0);
  EXPECT_DOUBLE_EQ(s.particles.placement.region_diameter, 2.5);
  ASSERT_EQ(s.particles.grading.size(), 2u);
  EXPECT_DOUBLE_EQ(s.particles.grading[0].diameter, 0.010);
  EXPECT_DOUBLE_EQ(s.particles.grading[1].passing, 1.0);
  EXPECT_DOUBLE_EQ(s.dem.thickness, 0.5);
  ASSERT_EQ(s.stages.size(), 1u);
  EXPECT_DOUBLE_EQ(s.stages[0].confining_pressure, 2e6);
  EXPECT_DOUBLE_EQ(s.stages[0].max_axial_strain, 0.18);
  EXPECT_EQ(s.stages[0].name, "biaxial_shear 1");
}

TEST(SceneReader, DeclaredEffectsAreBuiltAndOnlyThose)
{
  const SceneDef s = read_scene_string(R"(
[effects.gravity]
[effects.friction]
coefficient = 0.3
[effects.breakage]
enabled = false
)",
                                       "s.toml");
  ASSERT_TRUE(s.effects.gravity.has_value());
  EXPECT_DOUBLE_EQ(s.effects.gravity->acceleration.y(), rubble::GravityDef{}.acceleration.y());
  ASSERT_TRUE(s.effects.friction.has_value());
  EXPECT_DOUBLE_EQ(s.effects.friction->coefficient, 0.3);
  EXPECT_FALSE(s.effects.breakage.has_value());
  EXPECT_FALSE(s.effects.local_damping.has_value());
}

TEST(SceneReader, ExplicitPolygonsAreValidatedAndReoriented)
{
  const SceneDef s = read_scene_string(R"(
[particles]
source = "explicit"
[[particles.polygon]]
vertices_m = [[0, 0], [0, 1], [1, 1], [1, 0]]
)",
                                       "s.toml");
  ASSERT_EQ(s.particles.explicit_particles.size(), 1u);
  EXPECT_EQ(s.particles.explicit_particles[0].vertices.size(), 4u);
}

TEST(SceneErrors, MisspelledKeyNamesFileLineColumnAndSuggestsTheKey)
{
  const Error e = error_of("seed = 3\n[dem]\ntime_step_safty = 0.3\n");
  EXPECT_EQ(e.where(), "s.toml:3:1");
  EXPECT_NE(e.problem().find("unknown key 'dem.time_step_safty'"), std::string::npos);
  EXPECT_NE(e.hint().find("did you mean 'time_step_safety'"), std::string::npos);
}

TEST(SceneErrors, EveryUnknownKeyIsReportedAtOnceInFileOrder)
{
  // Two misspellings, in tables that finish in the other order ([dem] before the top level):
  // one error names both, the first in the file first, each with its location.
  const Error e = error_of("seedd = 3\n[dem]\ntime_step_safty = 0.3\n");
  EXPECT_EQ(e.where(), "s.toml:1:1");
  EXPECT_NE(e.problem().find("unknown key 'seedd'"), std::string::npos);
  const std::string text = e.what();
  EXPECT_NE(text.find("s.toml:3:1: error: unknown key 'dem.time_step_safty'"), std::string::npos)
      << text;
  EXPECT_NE(text.find("did you mean 'time_step_safety'"), std::string::npos) << text;
}

/// Where each "s.toml:LINE:COLUMN: error:" of a report is, in the order the report gives them.
static std::vector<std::pair<int, int>> reported_positions(const std::string& report)
{
  std::vector<std::pair<int, int>> out;
  const std::string tag = "s.toml:";
  for (std::size_t at = report.find(tag); at != std::string::npos; at = report.find(tag, at + 1))
  {
    int line = 0, column = 0, end = 0;
    if (std::sscanf(report.c_str() + at + tag.size(), "%d:%d: error:%n", &line, &column, &end) ==
            2 &&
        end > 0)
      out.emplace_back(line, column);
  }
  return out;
}

TEST(SceneErrors, TypeAndRangeErrorsAreAllReportedAtOnceInFileOrder)
{
  // Errors of every kind of single key, in tables the reader visits in another order than the
  // file's ([dem] and [crack] are read after [particles] and the stages): one report names
  // them all, each at its position, in file order.
  const std::string text = R"([dem]
time_step_safety = 1.5
engine = 3
[particles]
count = "many"
aspect_ratio_max = 50
[[stage]]
type = "relax"
unbalanced_force_ratio = -1
[crack]
element = "q3"
target_elements = 2.5
[[material]]
name = "rock"
ucs_mpa = true
)";
  const Error e = error_of(text);
  const std::string report = e.what();
  const std::vector<std::pair<int, int>> expected{{2, 20}, {3, 10},  {5, 9},   {6, 20},
                                                  {9, 26}, {11, 11}, {12, 19}, {15, 11}};
  EXPECT_EQ(reported_positions(report), expected) << report;
  EXPECT_EQ(e.where(), "s.toml:2:20");
  for (const char* problem :
       {"'dem.time_step_safety' = 1.5 is outside the allowed range",
        "'dem.engine' must be a string", "'particles.count' must be an integer, got a string",
        "'particles.aspect_ratio_max' = 50 is outside", "'stage[0].unbalanced_force_ratio' = -1",
        "'crack.element' 'q3' is not a valid choice", "'crack.target_elements' must be an integer",
        "'material[0].ucs_mpa' must be a number"})
    EXPECT_NE(report.find(problem), std::string::npos) << problem << "\n" << report;
  EXPECT_EQ(report.find("more errors not shown"), std::string::npos) << report;
}

TEST(SceneErrors, UnknownKeysAndValueErrorsShareOneReport)
{
  const Error e = error_of("seedd = 3\n[dem]\ntime_step_safety = 0\ntime_step_safty = 0.3\n");
  const std::vector<std::pair<int, int>> expected{{1, 1}, {3, 20}, {4, 1}};
  EXPECT_EQ(reported_positions(e.what()), expected) << e.what();
}

TEST(SceneErrors, AWrongSelectorDoesNotMakeTheTableKeysWrong)
{
  // The stage's type is misspelt: its keys are still checked for type and range, but not
  // against the default type (pressure_mpa would "not apply to isotropic_compaction").
  const Error e = error_of(
      "[boundary]\ntype = \"rubber_ring\"\n[[stage]]\ntype = \"hydrostatc\"\npressure_mpa = 2\n"
      "stress_tolerance = -1\n");
  const std::string report = e.what();
  const std::vector<std::pair<int, int>> expected{{4, 8}, {6, 20}};
  EXPECT_EQ(reported_positions(report), expected) << report;
  EXPECT_EQ(report.find("does not apply"), std::string::npos) << report;
  EXPECT_NE(report.find("did you mean \"hydrostatic\""), std::string::npos) << report;
}

TEST(SceneErrors, ChecksAcrossKeysWaitForAFileWithoutKeyErrors)
{
  // edges_max < edges_min is a check across keys; with a key error in the file it is not
  // made (the values may be defaults standing in for the wrong ones), and the report names
  // the key error alone. Alone, it is reported.
  const Error both = error_of("[particles]\nedges_min = 8\nedges_max = 5\ncount = -1\n");
  EXPECT_EQ(reported_positions(both.what()), (std::vector<std::pair<int, int>>{{4, 9}}))
      << both.what();
  const Error alone = error_of("[particles]\nedges_min = 8\nedges_max = 5\n");
  EXPECT_NE(alone.problem().find("edges_max is smaller than particles.edges_min"),
            std::string::npos)
      << alone.what();
}

TEST(SceneErrors, BeyondTheLimitTheReportSaysHowManyWereLeftOut)
{
  // 25 materials, each with a negative strength: 25 errors, of which the report shows the
  // first 20 in file order and counts the other 5.
  std::string text;
  for (int i = 0; i < 25; ++i)
    text += "[[material]]\nname = \"m" + std::to_string(i) + "\"\nucs_mpa = -1\n";
  const Error e = error_of(text);
  const std::string report = e.what();
  const std::vector<std::pair<int, int>> positions = reported_positions(report);
  ASSERT_EQ(positions.size(), 20u) << report;
  for (int i = 0; i < 20; ++i)
    EXPECT_EQ(positions[static_cast<std::size_t>(i)], std::make_pair(3 * i + 3, 11));
  EXPECT_NE(report.find("(5 more errors not shown)"), std::string::npos) << report;
  EXPECT_NE(report.find("'material[19].ucs_mpa'"), std::string::npos);
  EXPECT_EQ(report.find("'material[20].ucs_mpa'"), std::string::npos);
}

TEST(SceneErrors, UnknownTopLevelTable)
{
  const Error e = error_of("[partcles]\ncount = 3\n");
  EXPECT_EQ(e.where(), "s.toml:1:2");
  EXPECT_NE(e.hint().find("did you mean 'particles'"), std::string::npos);
}

TEST(SceneErrors, WrongTypeNamesTheValuePosition)
{
  const Error e = error_of("[particles]\ncount = \"many\"\n");
  EXPECT_EQ(e.where(), "s.toml:2:9");
  EXPECT_NE(e.problem().find("'particles.count' must be an integer, got a string"),
            std::string::npos);
}

TEST(SceneErrors, OutOfRangeValueGivesTheRange)
{
  const Error e = error_of("[dem]\ntime_step_safety = 1.5\n");
  EXPECT_EQ(e.where(), "s.toml:2:20");
  EXPECT_NE(e.problem().find("outside the allowed range (0, 0.5]"), std::string::npos);
  const Error neg = error_of("[[material]]\nucs_mpa = -5\n");
  EXPECT_NE(neg.problem().find("'material[0].ucs_mpa'"), std::string::npos);
}

TEST(SceneErrors, InvalidChoiceSuggestsTheNearestName)
{
  const Error e = error_of("[dem]\nengine = \"polygn\"\n");
  EXPECT_EQ(e.where(), "s.toml:2:10");
  EXPECT_NE(e.hint().find("did you mean \"polygon\""), std::string::npos);
}

TEST(SceneErrors, InvalidPolygonSaysWhatIsWrong)
{
  const Error e = error_of(R"([particles]
source = "explicit"
[[particles.polygon]]
vertices_m = [[0, 0], [1, 1], [2, 2]]
)");
  EXPECT_EQ(e.where(), "s.toml:4:14");
  EXPECT_NE(e.problem().find("particles.polygon[0].vertices_m"), std::string::npos);
  EXPECT_NE(e.problem().find("one line"), std::string::npos);
  const Error concave = error_of(R"([particles]
source = "explicit"
[[particles.polygon]]
vertices_m = [[0, 0], [2, 0], [1, 0.2], [2, 2], [0, 2]]
)");
  EXPECT_NE(concave.problem().find("not convex"), std::string::npos);
}

TEST(SceneErrors, KeyThatDoesNotApplyToTheStageType)
{
  const Error e = error_of("[boundary]\ntype = \"rubber_ring\"\n[[stage]]\ntype = \"relax\"\n"
                           "pressure_mpa = 2\n");
  EXPECT_EQ(e.where(), "s.toml:5:16");
  EXPECT_NE(e.problem().find("does not apply to 'relax'"), std::string::npos);
  EXPECT_NE(e.problem().find("hydrostatic"), std::string::npos);
}

TEST(SceneErrors, AHydrostaticStageEndsOneWay)
{
  // A hydrostatic stage ends when its area is constant, or (area_rate_inertial_number = 0)
  // on a static state: an unbalanced_force_ratio that would not be read is refused, where it
  // is written.
  const Error e = error_of(kStaged + "unbalanced_force_ratio = 1e-4\n");
  EXPECT_EQ(e.where(), "s.toml:8:26");
  EXPECT_NE(e.problem().find("area is constant"), std::string::npos) << e.problem();
  EXPECT_NE(e.hint().find("area_rate_inertial_number = 0"), std::string::npos) << e.hint();
  const SceneDef still = read_scene_string(
      kStaged + "unbalanced_force_ratio = 1e-4\narea_rate_inertial_number = 0\n", "s.toml");
  EXPECT_EQ(still.stages[1].area_rate_inertial_number, 0.0);
  EXPECT_EQ(still.stages[1].unbalanced_force_ratio, 1e-4);
  const SceneDef area = read_scene_string(kStaged + "area_rate_inertial_number = 2e-5\n", "s.toml");
  EXPECT_EQ(area.stages[1].area_rate_inertial_number, 2e-5);
}

TEST(SceneErrors, MissingRequiredKey)
{
  const Error e = error_of("[boundary]\ntype = \"rubber_ring\"\n[[stage]]\nname = \"a\"\n");
  EXPECT_NE(e.problem().find("needs the key 'type'"), std::string::npos);
  EXPECT_EQ(e.where().rfind("s.toml:3:", 0), 0u) << e.where();
}

TEST(SceneErrors, TomlSyntaxErrorHasAPosition)
{
  const Error e = error_of("seed = 1\n[dem\nengine = \"polygon\"\n");
  EXPECT_EQ(e.where().rfind("s.toml:2:", 0), 0u) << e.where();
  EXPECT_NE(e.problem().find("TOML syntax"), std::string::npos);
}

TEST(SceneErrors, BadGradingCurve)
{
  const Error e = error_of(R"([particles]
[[particles.grading]]
diameter_mm = 40
passing_percent = 0
[[particles.grading]]
diameter_mm = 30
passing_percent = 100
)");
  EXPECT_NE(e.problem().find("not coarser"), std::string::npos);
  EXPECT_EQ(e.where(), "s.toml:3:15");
}

TEST(SceneErrors, UndefinedMaterialAndDuplicateNames)
{
  const Error e = error_of("[particles]\nmaterial = \"basalt\"\n");
  EXPECT_EQ(e.where(), "s.toml:2:12");
  EXPECT_NE(e.problem().find("'basalt'"), std::string::npos);
  const Error d = error_of("[[material]]\nname = \"a\"\n[[material]]\nname = \"a\"\n");
  EXPECT_NE(d.problem().find("two materials"), std::string::npos);
}

TEST(SceneErrors, StagesNeedABoundary)
{
  const Error e = error_of("[[stage]]\ntype = \"relax\"\n");
  EXPECT_NE(e.problem().find("no boundary"), std::string::npos);
}

TEST(SceneErrors, StageFrictionNeedsTheFrictionEffect)
{
  const Error e = error_of(kStaged + "friction = 0.05\n");
  EXPECT_NE(e.problem().find("no friction"), std::string::npos);
  EXPECT_NE(e.where().find("s.toml:8:"), std::string::npos) << e.where();
  // With [effects.friction] the same stage is valid and keeps its own coefficient.
  const SceneDef s = read_scene_string(kStaged + "friction = 0.05\n[effects.friction]\n", "s.toml");
  EXPECT_DOUBLE_EQ(s.stages[1].friction, 0.05);
  EXPECT_LT(s.stages[0].friction, 0.0);
}

TEST(SceneErrors, GeneratorKeysDoNotApplyToExplicitParticles)
{
  const Error e = error_of(R"([particles]
source = "explicit"
count = 4
[[particles.polygon]]
vertices_m = [[0, 0], [1, 0], [0, 1]]
)");
  EXPECT_NE(e.problem().find("does not apply to 'explicit'"), std::string::npos);
}

TEST(SceneOverrides, SetReplacesAndCreatesKeys)
{
  const SceneDef s =
      read_scene_string(kStaged, "s.toml",
                        {"dem.engine=box2d", "particles.count=12", "stage[1].pressure_mpa=4",
                         "effects.gravity.enabled=true", "title=\"a b\""});
  EXPECT_EQ(s.dem.engine, "box2d");
  EXPECT_EQ(s.particles.count, 12);
  EXPECT_DOUBLE_EQ(s.stages[1].pressure, 4e6);
  EXPECT_TRUE(s.effects.gravity.has_value());
  EXPECT_EQ(s.title, "a b");
}

TEST(SceneOverrides, ErrorsNameTheOverride)
{
  const Error bad_value = error_of(kStaged, {"particles.count=abc"});
  EXPECT_EQ(bad_value.where(), "--set particles.count=abc");
  const Error unknown = error_of(kStaged, {"dem.engin=box2d"});
  EXPECT_EQ(unknown.where(), "--set dem.engin=box2d");
  EXPECT_NE(unknown.hint().find("did you mean 'engine'"), std::string::npos);
  const Error missing = error_of(kStaged, {"stage[5].pressure_mpa=1"});
  EXPECT_NE(missing.problem().find("has 2 [[stage]] entries"), std::string::npos);
  const Error no_eq = error_of(kStaged, {"seed"});
  EXPECT_NE(no_eq.problem().find("no '='"), std::string::npos);
}

TEST(SceneReference, ListsEveryKeyWithItsStructDefault)
{
  const std::string ref = rubble::io::scene_reference();
  for (const char* key :
       {"seed", "ucs_mpa", "density_kg_m3", "count", "diameter_mm", "vertices_m",
        "time_step_safety", "normal_stiffness_n_m", "interval_percent", "confining_pressure_mpa",
        "acceleration_m_s2", "[effects.breakage]", "[stage[]]", "[particles.grading[]]"})
    EXPECT_NE(ref.find(key), std::string::npos) << key;
  // The default printed for dem.time_step_safety is the struct's, in the key's unit.
  const std::size_t at = ref.find("time_step_safety");
  ASSERT_NE(at, std::string::npos);
  const std::string line = ref.substr(at, ref.find('\n', at) - at);
  std::ostringstream expected;
  expected << "default " << rubble::DemDef{}.time_step_safety;
  EXPECT_NE(line.find(expected.str()), std::string::npos) << line;
  EXPECT_NE(ref.find("(only for: hydrostatic)"), std::string::npos);
}

TEST(SceneReader, BreakageOutputKeys)
{
  const SceneDef s = read_scene_string("[output]\nsieve_sizes_mm = [50, 10]\n"
                                       "sub_circle_radius_fractions = [0.5]\n"
                                       "trajectory_step_percent = 2\n",
                                       "s.toml");
  EXPECT_EQ(s.output.sieve_sizes, (std::vector<double>{0.050, 0.010}));
  EXPECT_EQ(s.output.sub_circle_radii, (std::vector<double>{0.5}));
  EXPECT_DOUBLE_EQ(s.output.trajectory_strain_step, 0.02);
  const Error big = error_of("[output]\nsub_circle_radius_fractions = [0.5, 1.5]\n");
  EXPECT_EQ(big.where(), "s.toml:2:37");
  EXPECT_NE(big.problem().find("outside the allowed range (0, 1]"), std::string::npos);
  const Error zero = error_of("[output]\nsieve_sizes_mm = [0]\n");
  EXPECT_NE(zero.problem().find("'output.sieve_sizes_mm'"), std::string::npos) << zero.problem();
}
