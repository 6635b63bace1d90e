#include "rubble/io/scene_reader.h"

#include "rubble/error.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <toml++/toml.h>

namespace rubble::io
{
namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------
// Units and ranges (in the units the scene is written in).

struct Unit
{
  const char* name;
  double to_si;
};
constexpr Unit kOne{"1", 1.0};
constexpr Unit kPercent{"%", 0.01};
constexpr Unit kPercentKept{"%", 1.0}; ///< a percentage the definition struct keeps in %
constexpr Unit kMetre{"m", 1.0};
constexpr Unit kMillimetre{"mm", 1e-3};
constexpr Unit kMPa{"MPa", 1e6};
constexpr Unit kGPa{"GPa", 1e9};
constexpr Unit kKgPerM3{"kg/m^3", 1.0};
constexpr Unit kNPerM{"N/m", 1.0};
constexpr Unit kPerSecond{"1/s", 1.0};
constexpr Unit kMPerS2{"m/s^2", 1.0};
constexpr Unit kKilonewton{"kN", 1e3};
constexpr Unit kDegree{"deg", 3.14159265358979323846 / 180.0};
constexpr Unit kMPaSqrtM{"MPa m^0.5", 1e6};

struct Range
{
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;

  bool contains(double x) const
  {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  std::string text() const;
};
Range any()
{
  return {};
}
Range positive()
{
  return {0.0, kInf, true, false};
}
Range non_negative()
{
  return {0.0, kInf, false, false};
}
Range closed(double lo, double hi)
{
  return {lo, hi, false, false};
}
Range half_open(double lo, double hi)
{
  return {lo, hi, false, true};
} // [lo, hi)
Range open_closed(double lo, double hi)
{
  return {lo, hi, true, false};
} // (lo, hi]
Range open(double lo, double hi)
{
  return {lo, hi, true, true};
}

/// Lengths of grains and specimens, in mm: from 1 micrometre to 100 m. Reason: far beyond
/// what rock testing measures on either side, and far from where areas (mm^2 -> m^2) and
/// masses under- or overflow; 1e-300 mm would make every vertex coincide.
Range specimen_length_mm()
{
  return closed(1e-3, 1e5);
}

std::string number_text(double x)
{
  if (x == kInf)
    return "inf";
  if (x == -kInf)
    return "-inf";
  std::ostringstream s;
  s << std::setprecision(10) << x;
  return s.str();
}

std::string Range::text() const
{
  if (lo == -kInf && hi == kInf)
    return "";
  return std::string(lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) +
         (hi_open || hi == kInf ? ")" : "]");
}

const char* type_name(const toml::node& n)
{
  switch (n.type())
  {
  case toml::node_type::string:
    return "a string";
  case toml::node_type::integer:
    return "an integer";
  case toml::node_type::floating_point:
    return "a number";
  case toml::node_type::boolean:
    return "a boolean";
  case toml::node_type::array:
    return "an array";
  case toml::node_type::table:
    return "a table";
  default:
    return "a date or time";
  }
}

/// The value of a TOML integer or floating-point node, or nothing for any other node.
std::optional<double> as_number(const toml::node& n)
{
  if (auto i = n.as_integer())
    return static_cast<double>(i->get());
  if (auto f = n.as_floating_point())
    return f->get();
  return std::nullopt;
}

std::size_t edit_distance(const std::string& a, const std::string& b)
{
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
  {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
    {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1] ? 1u : 0u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string join(const std::vector<std::string>& v, const char* sep = ", ")
{
  std::string s;
  for (const std::string& x : v)
    s += (s.empty() ? "" : sep) + x;
  return s;
}

// ---------------------------------------------------------------------------------------
// Reading context: file name, command-line overrides, and the reference being described.

struct Context
{
  std::string file;
  std::map<std::string, std::string> overrides; ///< full key path -> "--set ..." text
  std::map<std::string, std::string> locations; ///< full key path -> where it was written
  /// Errors of single keys found so far (unknown keys, wrong types, values out of range or not
  /// among the choices, missing required keys, invalid polygons): reading goes on past them, so
  /// that one report names them all in file order, up to kMaxReportedErrors.
  std::vector<Error> errors;
  bool describe = false;
  std::vector<SceneTableDoc> reference; ///< describe mode: the tables in reading order

  SceneTableDoc& table_doc(const std::string& table)
  {
    for (SceneTableDoc& t : reference)
      if (t.table == table)
        return t;
    reference.push_back({table, "", {}});
    return reference.back();
  }

  std::string where(const toml::source_region& region, const std::string& path) const
  {
    if (region.begin.line == 0)
    {
      // Written by --set (no source position): name the override, or its closest parent.
      for (std::string p = path; !p.empty();)
      {
        const auto it = overrides.find(p);
        if (it != overrides.end())
          return it->second;
        const std::size_t cut = p.find_last_of(".[");
        p = cut == std::string::npos ? std::string() : p.substr(0, cut);
      }
      return "--set";
    }
    return file + ":" + std::to_string(region.begin.line) + ":" +
           std::to_string(region.begin.column);
  }
  std::string location_of(const std::string& path) const
  {
    const auto it = locations.find(path);
    return it != locations.end() ? it->second : file;
  }
};

// ---------------------------------------------------------------------------------------
// Reader: reads the keys of one table into struct fields, checking types, ranges and
// applicability, and in describe mode writes their reference instead.

class Reader
{
public:
  Reader(Context& ctx, const toml::table* table, std::string path)
      : ctx_(ctx), table_(ctx.describe ? nullptr : table), path_(std::move(path)),
        errors_at_start_(ctx.errors.size())
  {
  }

  /// A heading in the reference.
  void section(const std::string& doc)
  {
    if (ctx_.describe)
      ctx_.table_doc(path_.empty() ? "top level" : path_).doc = doc;
  }

  /// Keys that follow apply only when the table's selector (stage type, particle source)
  /// is one of `kinds`; empty: always.
  void only_for(std::vector<std::string> kinds, std::string current)
  {
    only_for_ = std::move(kinds);
    current_kind_ = std::move(current);
  }

  void real(const std::string& key, double& target, Unit unit, Range range, const std::string& doc,
            bool required = false)
  try
  {
    const toml::node* n = lookup(
        key, [&] { return number_text(target / unit.to_si); }, std::string("number, ") + unit.name,
        range.text(), doc, required);
    if (!n)
      return;
    const std::optional<double> number = as_number(*n);
    if (!number)
      fail(*n, key, "must be a number in " + std::string(unit.name) + ", got " + type_name(*n),
           "write it as a number, for example " + key + " = " + number_text(target / unit.to_si));
    const double v = *number;
    if (!std::isfinite(v) || !range.contains(v))
      fail(*n, key, "= " + number_text(v) + " is outside the allowed range " + range.text(),
           "give a value in " + range.text() + " (" + unit.name + ")");
    // A value in range can still overflow in SI units (1e308 kN is not a finite N).
    if (!std::isfinite(v * unit.to_si))
      fail(*n, key, "= " + number_text(v) + " " + unit.name + " is not a finite number in SI units",
           "give a value in " + range.text() + " (" + unit.name + ")");
    target = v * unit.to_si;
  }
  catch (const Error& e)
  {
    record(e);
  }

  template <class Int>
  void integer(const std::string& key, Int& target, Range range, const std::string& doc)
  try
  {
    const toml::node* n = lookup(
        key, [&] { return std::to_string(target); }, "integer", range.text(), doc);
    if (!n)
      return;
    const auto i = n->as_integer();
    if (!i)
      fail(*n, key, std::string("must be an integer, got ") + type_name(*n),
           "write a whole number without a decimal point");
    const auto v = i->get();
    bool fits = std::numeric_limits<Int>::is_signed || v >= 0;
    if constexpr (sizeof(Int) < sizeof(std::int64_t))
      fits = fits && v <= static_cast<std::int64_t>(std::numeric_limits<Int>::max()) &&
             v >= static_cast<std::int64_t>(std::numeric_limits<Int>::min());
    if (!fits || !range.contains(static_cast<double>(v)))
      fail(*n, key, "= " + std::to_string(v) + " is outside the allowed range " + range.text(),
           "give a whole number in " + range.text());
    target = static_cast<Int>(v);
  }
  catch (const Error& e)
  {
    record(e);
  }

  /// A number without a default value: `target` keeps its value when the key is absent, and
  /// the reference shows `default_text` (what applies instead).
  void optional_real(const std::string& key, double& target, Unit unit, Range range,
                     const std::string& default_text, const std::string& doc)
  try
  {
    const toml::node* n = lookup(
        key, [&] { return default_text; }, std::string("number, ") + unit.name, range.text(), doc);
    if (!n)
      return;
    const std::optional<double> number = as_number(*n);
    if (!number)
      fail(*n, key, "must be a number in " + std::string(unit.name) + ", got " + type_name(*n),
           "write it as a number, for example " + key + " = 1000");
    const double v = *number;
    if (!std::isfinite(v) || !range.contains(v))
      fail(*n, key, "= " + number_text(v) + " is outside the allowed range " + range.text(),
           "give a value in " + range.text() + " (" + unit.name + ")");
    target = v * unit.to_si;
  }
  catch (const Error& e)
  {
    record(e);
  }

  void boolean(const std::string& key, bool& target, const std::string& doc)
  try
  {
    const toml::node* n = lookup(
        key, [&] { return std::string(target ? "true" : "false"); }, "boolean", "", doc);
    if (!n)
      return;
    const auto b = n->as_boolean();
    if (!b)
      fail(*n, key, std::string("must be true or false, got ") + type_name(*n),
           "write " + key + " = true or " + key + " = false");
    target = b->get();
  }
  catch (const Error& e)
  {
    record(e);
  }

  void text(const std::string& key, std::string& target, const std::string& doc)
  try
  {
    const toml::node* n = lookup(
        key, [&] { return "\"" + target + "\""; }, "string", "", doc);
    if (!n)
      return;
    const auto s = n->as_string();
    if (!s)
      fail(*n, key, std::string("must be a string, got ") + type_name(*n),
           "put the value in double quotes");
    target = s->get();
  }
  catch (const Error& e)
  {
    record(e);
  }

  /// A string from a fixed set of names.
  void name(const std::string& key, std::string& target, const std::vector<std::string>& options,
            const std::string& doc, bool required = false)
  try
  {
    const toml::node* n = lookup(
        key, [&] { return "\"" + target + "\""; }, "string", "one of: " + join(options), doc,
        required);
    if (!n)
      return;
    const auto s = n->as_string();
    if (!s)
      fail(*n, key, std::string("must be a string, got ") + type_name(*n),
           "write one of: " + join(options));
    if (std::find(options.begin(), options.end(), s->get()) == options.end())
    {
      std::string hint = "write one of: " + join(options);
      if (const std::string near = nearest(s->get(), options); !near.empty())
        hint = "did you mean \"" + near + "\"? (" + hint + ")";
      fail(*n, key, "'" + s->get() + "' is not a valid choice", hint);
    }
    target = s->get();
  }
  catch (const Error& e)
  {
    record(e);
  }

  /// A name that selects an enumerator. A `selector` chooses which of the table's keys apply
  /// (see only_for): when it is wrong or missing, the table's keys are still read and checked,
  /// but not whether they apply (that would be judged against a kind the user did not mean).
  template <class E>
  void choice(const std::string& key, E& target,
              const std::vector<std::pair<std::string, E>>& options, const std::string& doc,
              bool required = false, bool selector = false)
  {
    const std::size_t errors_before = ctx_.errors.size();
    std::vector<std::string> names;
    std::string current;
    for (const auto& [n, e] : options)
    {
      names.push_back(n);
      if (e == target)
        current = n;
    }
    name(key, current, names, doc, required);
    if (selector && ctx_.errors.size() > errors_before)
      selector_failed_ = true;
    for (const auto& [n, e] : options)
      if (n == current)
        target = e;
  }

  void vec2(const std::string& key, Vec2& target, Unit unit, const std::string& doc)
  try
  {
    const toml::node* n = lookup(
        key,
        [&]
        {
          return "[" + number_text(target.x() / unit.to_si) + ", " +
                 number_text(target.y() / unit.to_si) + "]";
        },
        std::string("[x, y], ") + unit.name, "", doc);
    if (!n)
      return;
    target = point(*n, key, unit);
  }
  catch (const Error& e)
  {
    record(e);
  }

  /// An array of numbers, each in `range` (scene units).
  void reals(const std::string& key, std::vector<double>& target, Unit unit, Range range,
             const std::string& doc)
  try
  {
    const toml::node* n = lookup(
        key,
        [&]
        {
          std::string t = "[";
          for (std::size_t i = 0; i < target.size(); ++i)
            t += (i ? ", " : "") + number_text(target[i] / unit.to_si);
          return t + "]";
        },
        std::string("[numbers], ") + unit.name, range.text(), doc);
    if (!n)
      return;
    const auto a = n->as_array();
    if (!a)
      fail(*n, key, std::string("must be an array of numbers, got ") + type_name(*n),
           "write for example " + key + " = [0, 5, 10]");
    target.clear();
    for (const toml::node& e : *a)
    {
      const std::optional<double> number = as_number(e);
      if (!number)
        fail(e, key, std::string("has an element that is ") + type_name(e),
             "every element is a number");
      const double v = *number;
      if (!std::isfinite(v) || !range.contains(v))
        fail(e, key, "has " + number_text(v) + ", outside the allowed range " + range.text(),
             "give values in " + range.text() + " (" + unit.name + ")");
      target.push_back(v * unit.to_si);
    }
  }
  catch (const Error& e)
  {
    record(e);
  }

  /// An array of [x, y] points, e.g. the vertices of a polygon.
  void points(const std::string& key, std::vector<Vec2>& target, Unit unit, const std::string& doc,
              bool required = false)
  try
  {
    const toml::node* n = lookup(
        key, [] { return std::string("(none)"); }, std::string("[[x, y], ...], ") + unit.name, "",
        doc, required);
    if (!n)
      return;
    const auto a = n->as_array();
    if (!a)
      fail(*n, key, std::string("must be an array of [x, y] points, got ") + type_name(*n),
           "write for example " + key + " = [[0, 0], [1, 0], [0, 1]]");
    target.clear();
    for (const toml::node& p : *a)
      target.push_back(point(p, key, unit));
  }
  catch (const Error& e)
  {
    record(e);
  }

  /// Calls `read(sub_reader)` for the sub-table `key` if it is present (or, when describing,
  /// once with the defaults). Returns whether it was present.
  template <class Fn>
  bool table(const std::string& key, Fn&& read)
  try
  {
    known_.insert(key);
    if (ctx_.describe)
    {
      Reader sub(ctx_, nullptr, join_path(key));
      read(sub);
      return false;
    }
    const toml::node* n = table_ ? table_->get(key) : nullptr;
    if (!n)
      return false;
    const auto t = n->as_table();
    if (!t)
      fail(*n, key, std::string("must be a table, got ") + type_name(*n),
           "write it as a section [" + join_path(key) + "] with keys below it");
    check_applies(*n, key);
    Reader sub(ctx_, t, join_path(key));
    sub.read_guarded([&] { read(sub); });
    sub.finish();
    return true;
  }
  catch (const Error& e)
  {
    record(e);
    return false;
  }

  /// Calls `read(sub_reader, index)` for each table of the array of tables `key`.
  /// Returns the number of tables (when describing, calls once with index -1).
  template <class Fn>
  int tables(const std::string& key, Fn&& read)
  try
  {
    known_.insert(key);
    if (ctx_.describe)
    {
      Reader sub(ctx_, nullptr, join_path(key) + "[]");
      read(sub, -1);
      return 0;
    }
    const toml::node* n = table_ ? table_->get(key) : nullptr;
    if (!n)
      return 0;
    const auto a = n->as_array();
    if (!a || !a->is_array_of_tables())
      fail(*n, key, std::string("must be an array of tables, got ") + type_name(*n),
           "write each entry as a section [[" + join_path(key) + "]]");
    check_applies(*n, key);
    int i = 0;
    for (const toml::node& e : *a)
    {
      Reader sub(ctx_, e.as_table(), join_path(key) + "[" + std::to_string(i) + "]");
      sub.read_guarded([&] { read(sub, i); });
      sub.finish();
      ++i;
    }
    return i;
  }
  catch (const Error& e)
  {
    record(e);
    return 0;
  }

  /// Every key of the table must have been read: the rest are unknown.
  void finish()
  {
    if (!table_)
      return;
    for (auto&& [k, v] : *table_)
    {
      const std::string key(k.str());
      if (known_.count(key))
        continue;
      std::string hint = "remove it, or see `rubble help scene` for the keys of [" +
                         (path_.empty() ? std::string("top level") : path_) + "]";
      const std::vector<std::string> candidates(known_.begin(), known_.end());
      if (const std::string near = nearest(key, candidates); !near.empty())
        hint = "did you mean '" + near + "'? (" + hint + ")";
      ctx_.errors.emplace_back("unknown key '" + join_path(key) + "'", hint,
                               ctx_.where(k.source(), join_path(key)));
    }
  }

  const std::string& path() const { return path_; }
  /// No error found in this table so far (checks across its keys are meaningful).
  bool clean() const { return ctx_.errors.size() == errors_at_start_; }
  /// Keeps `e` for the report and goes on reading.
  void record(const Error& e) { ctx_.errors.push_back(e); }
  /// Runs `read` (a table's keys), keeping an error that escapes it (a check of the table's
  /// values, such as an invalid polygon) for the report; the keys after it in that table are
  /// not read.
  template <class Fn>
  void read_guarded(Fn&& read)
  {
    try
    {
      read();
    }
    catch (const Error& e)
    {
      record(e);
    }
  }
  /// Where the key `full_path` was written (after it was read).
  std::string location(const std::string& full_path) const { return ctx_.location_of(full_path); }
  std::string join_path(const std::string& key) const
  {
    return path_.empty() ? key : path_ + "." + key;
  }
  /// Location of the table itself (for checks across keys).
  std::string where_table() const
  {
    return table_ ? ctx_.where(table_->source(), path_) : ctx_.file;
  }

private:
  template <class DefaultText>
  const toml::node* lookup(const std::string& key, DefaultText&& default_text,
                           const std::string& type, const std::string& range,
                           const std::string& doc, bool required = false)
  {
    known_.insert(key);
    if (ctx_.describe)
    {
      std::string d = doc;
      if (!only_for_.empty())
        d += " (only for: " + join(only_for_) + ")";
      ctx_.table_doc(path_.empty() ? "top level" : path_)
          .keys.push_back(
              {key, type, required ? std::string() : default_text(), range, d, required});
      return nullptr;
    }
    const toml::node* n = table_ ? table_->get(key) : nullptr;
    if (!n)
    {
      if (required)
        throw Error("[" + path_ + "] needs the key '" + key + "'",
                    "add " + key + " = ... (see `rubble help scene`)", where_table());
      return nullptr;
    }
    check_applies(*n, key);
    ctx_.locations[join_path(key)] = ctx_.where(n->source(), join_path(key));
    return n;
  }

  void check_applies(const toml::node& n, const std::string& key)
  {
    if (!only_for_.empty() && !selector_failed_ &&
        std::find(only_for_.begin(), only_for_.end(), current_kind_) == only_for_.end())
      fail(n, key,
           "does not apply to '" + current_kind_ + "' (it applies to: " + join(only_for_) + ")",
           "remove it, or change the selector of [" + path_ + "]");
  }

  Vec2 point(const toml::node& n, const std::string& key, Unit unit)
  {
    const auto a = n.as_array();
    if (!a || a->size() != 2)
      fail(n, key, "needs points written as [x, y]",
           "write each point as [x, y] in " + std::string(unit.name));
    double xy[2];
    for (int i = 0; i < 2; ++i)
    {
      const toml::node& c = *a->get(static_cast<std::size_t>(i));
      const std::optional<double> number = as_number(c);
      if (!number)
        fail(c, key, std::string("has a coordinate that is ") + type_name(c),
             "coordinates are numbers");
      xy[i] = *number;
      if (!std::isfinite(xy[i]))
        fail(c, key, "has a coordinate that is not finite", "coordinates are finite numbers");
    }
    return Vec2(xy[0], xy[1]) * unit.to_si;
  }

  static std::string nearest(const std::string& word, const std::vector<std::string>& options)
  {
    std::string best;
    std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
    for (const std::string& o : options)
    {
      const std::size_t d = edit_distance(word, o);
      if (d < best_d)
      {
        best_d = d;
        best = o;
      }
    }
    return best;
  }

  [[noreturn]] void fail(const toml::node& n, const std::string& key, const std::string& problem,
                         const std::string& hint) const
  {
    throw Error("'" + join_path(key) + "' " + problem, hint,
                ctx_.where(n.source(), join_path(key)));
  }

  Context& ctx_;
  const toml::table* table_;
  std::string path_;
  std::set<std::string> known_;
  std::vector<std::string> only_for_;
  std::string current_kind_;
  bool selector_failed_ = false; ///< the table's selector was wrong or missing
  std::size_t errors_at_start_;  ///< ctx_.errors.size() when this table's reading began
};

// ---------------------------------------------------------------------------------------
// The scene's keys. This is the one place where keys, units, ranges and meanings are given.

void read_material(Reader& r, MaterialDef& m)
{
  r.section("A material; particles refer to it by name. Defaults: Table 2 of the paper.");
  r.text("name", m.name, "name that particles.material and polygons refer to");
  r.real("density_kg_m3", m.density, kKgPerM3, positive(), "mass density");
  r.real("youngs_modulus_gpa", m.youngs_modulus, kGPa, positive(),
         "Young's modulus E (the paper's Table 2 loses it; a 2D traction-loaded particle's "
         "stress does not depend on it)");
  r.real("poisson_ratio", m.poisson_ratio, kOne, half_open(0.0, 0.5), "Poisson's ratio");
  r.real("ucs_mpa", m.ucs, kMPa, positive(),
         "uniaxial compressive strength sigma_ci of the intact rock (Hoek-Brown)");
  r.real("hoek_brown_mi", m.hoek_brown_mi, kOne, positive(), "Hoek-Brown constant m_i");
  r.real("fracture_toughness_mpa_sqrt_m", m.fracture_toughness, kMPaSqrtM, non_negative(),
         "mode-I fracture toughness K_Ic; sets the critical distance of crack growth "
         "(crack.growth = critical_distance). 0: from the tensile strength ucs / m_i by "
         "Zhang's rock relation K_Ic = sigma_t / 6.88 m^-0.5");
}

void read_particles(Reader& r, ParticleSetDef& p)
{
  r.section("The particle set: the paper's generator (angular polygons inscribed in ellipses, "
            "sized by a grading curve, placed loosely in a circle) or an explicit list.");
  static const std::vector<std::pair<std::string, ParticleSource>> sources{
      {"generator", ParticleSource::generator}, {"explicit", ParticleSource::explicit_list}};
  r.choice("source", p.source, sources, "where the particles come from", false, true);
  const std::string source = p.source == ParticleSource::generator ? "generator" : "explicit";
  r.text("material", p.material, "material of the particles (a [[material]] name)");
  r.only_for({"generator"}, source);
  r.integer("count", p.count, closed(1, 1e7), "number of particles");
  r.integer("shape_types", p.shape.n_types, closed(1, 1e4),
            "number of particle types (the paper uses a limited set of shapes)");
  r.integer("edges_min", p.shape.edges_min, closed(3, 64), "fewest edges of a type");
  r.integer("edges_max", p.shape.edges_max, closed(3, 64), "most edges of a type");
  // Reason for 20: rock grains are far less elongated (flaky ballast about 3); beyond it a
  // polygon inscribed in the ellipse degenerates to a needle the DEM time step cannot follow.
  r.real("aspect_ratio_min", p.shape.aspect_ratio_min, kOne, closed(1.0, 20.0),
         "smallest aspect ratio of the ellipse a type is inscribed in");
  r.real("aspect_ratio_max", p.shape.aspect_ratio_max, kOne, closed(1.0, 20.0),
         "largest aspect ratio of the ellipse");
  r.real("angular_jitter", p.shape.angular_jitter, kOne, half_open(0.0, 1.0),
         "random shift of the vertex angles, as a fraction of the even spacing (0: regular)");
  r.real("solid_fraction", p.placement.solid_fraction, kOne, open(0.0, 1.0),
         "solid area / circle area, sizes the placement circle when region_diameter_m = 0");
  r.real("region_diameter_m", p.placement.region_diameter, kMetre, non_negative(),
         "diameter of the placement circle; 0: from solid_fraction");
  r.vec2("centre_m", p.placement.centre, kMetre, "centre of the placement circle");
  r.integer("max_attempts", p.placement.max_attempts, closed(1, 1e9),
            "random positions tried per particle before the placement gives up");
  const int n_grading = r.tables(
      "grading",
      [&](Reader& g, int i)
      {
        g.section(
            "One point of the grading curve (mass passing against equivalent diameter), "
            "finest first. Default: 0 % at 35 mm, 100 % at 57 mm (the paper's Fig. 12 range).");
        GradingPoint pt;
        double passing_percent = 0.0;
        g.real("diameter_mm", pt.diameter, kMillimetre, specimen_length_mm(),
               "equivalent diameter (circle of the same area)", true);
        g.real("passing_percent", passing_percent, kPercentKept, closed(0.0, 100.0),
               "mass percentage of particles finer than diameter_mm", true);
        pt.passing = passing_percent / 100.0;
        if (i == 0)
          p.grading.clear();
        if (i >= 0)
          p.grading.push_back(pt);
      });
  (void)n_grading;
  r.only_for({"explicit"}, source);
  r.tables("polygon",
           [&](Reader& g, int i)
           {
             g.section("One explicitly given particle (particles.source = \"explicit\").");
             ExplicitParticleDef e;
             g.points("vertices_m", e.vertices, kMetre,
                      "vertices of a convex polygon, in order around it (either direction)", true);
             g.text("material", e.material, "material name; empty: particles.material");
             if (i >= 0 && g.clean())
             {
               try
               {
                 ConvexPolygon check(e.vertices);
               }
               catch (const Error& err)
               {
                 throw Error("'" + g.join_path("vertices_m") +
                                 "' is not a valid particle: " + err.problem(),
                             err.hint(), g.location(g.join_path("vertices_m")));
               }
               p.explicit_particles.push_back(std::move(e));
             }
           });
  r.only_for({}, "");
}

void read_stage(Reader& r, StageDef& s, int index)
{
  r.section("One loading stage; stages run in the order given.");
  static const std::vector<std::pair<std::string, StageType>> types{
      {"isotropic_compaction", StageType::isotropic_compaction},
      {"relax", StageType::relax},
      {"hydrostatic", StageType::hydrostatic},
      {"biaxial_shear", StageType::biaxial_shear}};
  r.choice("type", s.type, types, "what the stage does", true, true);
  std::string type;
  for (const auto& [n, t] : types)
    if (t == s.type)
      type = n;
  s.name = type + " " + std::to_string(index + 1);
  r.text("name", s.name, "name shown in progress and outputs (default: type and number)");
  r.integer("max_cycles", s.max_cycles, closed(1, 1e15), "DEM cycles at most");
  r.only_for({"isotropic_compaction"}, type);
  r.real("strain_rate_per_s", s.strain_rate, kPerSecond, positive(),
         "isotropic compaction strain rate");
  r.real("target_void_ratio", s.target_void_ratio, kOne, positive(),
         "compaction stops at this void ratio (void area / solid area)");
  r.only_for({}, "");
  r.real("friction", s.friction, kOne, any(),
         "friction coefficient during this stage (restored after it); negative: the scene's "
         "[effects.friction]. Preparing a loose sample with raised friction, or a dense one "
         "with lowered friction, is the standard way to set the void ratio");
  r.only_for({"relax", "hydrostatic"}, type);
  r.real("unbalanced_force_ratio", s.unbalanced_force_ratio, kOne, positive(),
         "static when the mean unbalanced force over the mean contact force is below this "
         "(a hydrostatic stage reads it only with area_rate_inertial_number = 0)");
  r.only_for({"hydrostatic"}, type);
  r.real("pressure_mpa", s.pressure, kMPa, positive(), "hydrostatic pressure to reach");
  r.real("area_rate_inertial_number", s.area_rate_inertial_number, kOne, closed(0.0, 1.0),
         "the stage ends when the stress is within stress_tolerance and the area is constant "
         "(the paper's protocol): the magnitude of the area's relative rate times d sqrt(rho/p) "
         "(d the grains' mean equivalent diameter), over 10 inertial times d sqrt(rho/p) after "
         "the stress first came within tolerance, is below this (summary.json reports the last "
         "window's: area_rate_inertial_number_end); 0: it ends on a static state instead "
         "(unbalanced_force_ratio)");
  r.real("max_strain_rate_per_s", s.max_strain_rate, kPerSecond, positive(),
         "the servo's largest boundary strain rate per direction while it loads the sample "
         "(lower: a slower, more quasi-static loading, at more DEM cycles)");
  r.only_for({"hydrostatic", "biaxial_shear"}, type);
  r.real("stress_tolerance", s.stress_tolerance, kOne, positive(),
         "relative tolerance of the stress servo");
  r.only_for({"biaxial_shear"}, type);
  r.real("confining_pressure_mpa", s.confining_pressure, kMPa, positive(),
         "constant horizontal stress during shear");
  r.real("axial_strain_rate_per_s", s.axial_strain_rate, kPerSecond, positive(),
         "vertical compression strain rate; a wider or stiffer sample needs a slower one: "
         "above 1.2 for C rate T / p (summary.json transit_stress_ratio; C the assembly's "
         "stiffness, T a wave's transit of the sample; the paper's 1194 grains 0.94 at "
         "0.25 /s) sigma_2 overshoots the confining pressure (a warning)");
  r.real("max_axial_strain_percent", s.max_axial_strain, kPercent, open_closed(0.0, 100.0),
         "shear ends at this axial strain");
  r.only_for({}, "");
}

template <class Def>
void read_effect(Reader& r, const std::string& key, std::optional<Def>& target,
                 const std::string& doc, void (*keys)(Reader&, Def&))
{
  r.table(key,
          [&](Reader& e)
          {
            e.section(doc + " Declaring the table switches the effect on.");
            Def d;
            bool enabled = true;
            e.boolean("enabled", enabled,
                      "false switches the effect off without removing the table");
            keys(e, d);
            if (enabled)
              target = d;
          });
}

void read_scene_keys(Context& ctx, const toml::table* root, SceneDef& s)
{
  Reader r(ctx, root, "");
  r.section("A rubble scene. Every quantity carries its unit in its key; inside, rubble "
            "uses SI units. A table that is not declared is not built and costs nothing.");
  r.text("title", s.title, "free text, copied to the outputs");
  r.integer("seed", s.seed, non_negative(), "seed of every random choice (reproducible)");
  r.boolean("strict", s.strict,
            "true: a run with a warning (a stage that stopped at max_cycles short of its target, "
            "a shear above the quasi-static inertial number 1e-3 or too fast for its sample's "
            "wave transit, a shear started while the sample still creeps at over a quarter of "
            "its rate, a failed plot) exits with status 4; its results are still written");

  int n_materials = r.tables("material",
                             [&](Reader& m, int i)
                             {
                               MaterialDef def;
                               read_material(m, def);
                               if (i == 0)
                                 s.materials.clear();
                               if (i >= 0)
                                 s.materials.push_back(def);
                             });
  (void)n_materials;

  r.table("particles", [&](Reader& p) { read_particles(p, s.particles); });

  r.table("boundary",
          [&](Reader& b)
          {
            b.section("The boundary of the assembly. Without this table there is none.");
            static const std::vector<std::pair<std::string, BoundaryType>> types{
                {"none", BoundaryType::none},
                {"rubber_ring", BoundaryType::rubber_ring},
                {"servo_walls", BoundaryType::servo_walls}};
            b.choice("type", s.boundary.type, types,
                     "rubber_ring: the paper's (boundary particles on the convex envelope); "
                     "servo_walls: four rigid servo-controlled walls");
          });

  r.tables("stage",
           [&](Reader& st, int i)
           {
             StageDef def;
             read_stage(st, def, std::max(i, 0));
             if (i >= 0)
               s.stages.push_back(def);
           });

  r.table("dem",
          [&](Reader& d)
          {
            d.section("The DEM engine and its parameters (defaults: Table 2 of the paper).");
            d.name("engine", s.dem.engine, {"polygon", "box2d"},
                   "polygon: rubble's overlap-area engine; box2d: Box2D 2.4 for cross-checks");
            d.real("thickness_m", s.dem.thickness, kMetre, positive(), "out-of-plane thickness");
            d.real("normal_stiffness_n_m", s.dem.normal_stiffness, kNPerM, positive(),
                   "contact normal stiffness (or give dem.normal_stiffness_ratio, not both)");
            d.optional_real("normal_stiffness_ratio", s.dem.normal_stiffness_ratio, kOne,
                            positive(), "(none)",
                            "contact normal stiffness as kappa = k_n / (p t), p the biaxial "
                            "stages' confining pressure, t = thickness_m; the contacts then "
                            "overlap by about 1 / kappa of a face; tangential_stiffness_n_m "
                            "defaults to k_n");
            d.real("tangential_stiffness_n_m", s.dem.tangential_stiffness, kNPerM, non_negative(),
                   "contact tangential stiffness");
            d.real("time_step_safety", s.dem.time_step_safety, kOne, open_closed(0.0, 0.5),
                   "time step = safety x sqrt(m_min / k_n); beyond 0.5 the explicit scheme is not "
                   "reliably stable for dense assemblies (measured: 0.8 never becomes static)");
            d.real("fragment_mass_floor", s.dem.fragment_mass_floor, kOne, closed(0.0, 1.0),
                   "polygon engine only: a fragment lighter than this fraction of the lightest "
                   "intact grain moves with that grain's mass (density scaling), so breakage "
                   "does not shrink the time step; 0: physical masses");
            d.real("ring_stiffness_ratio", s.dem.ring_stiffness_ratio, kOne, non_negative(),
                   "polygon engine, rubber ring only: 0, the ring prescribes each boundary "
                   "particle's velocity (the paper's); > 0, each boundary particle moves by its "
                   "forces and is tied to the ring's motion by a spring of kappa_ring p t and a "
                   "critical damper (a compliant ring: neighbours on the ring cannot overlap "
                   "beyond their force); at most normal_stiffness_ratio");
            d.integer("box2d_velocity_iterations", s.dem.box2d_velocity_iterations, closed(1, 1000),
                      "box2d engine only: velocity iterations of Box2D's contact solver per step");
            d.integer("box2d_position_iterations", s.dem.box2d_position_iterations, closed(1, 1000),
                      "box2d engine only: position iterations of Box2D's contact solver per step");
            d.real("box2d_length_scale", s.dem.box2d_length_scale, kOne, closed(1.0, 1000.0),
                   "box2d engine only: Box2D length units per metre; resting polygons keep a "
                   "gap of 0.02 units (Box2D's polygon skin less its slop)");
          });

  r.table(
      "crack",
      [&](Reader& c)
      {
        c.section("The crack solver, used when [effects.breakage] is declared, and for specimen "
                  "tests.");
        c.name(
            "solver", s.crack.solver, {"xfem", "fem_line"},
            "xfem: Heaviside-enriched XFEM (deal.II); fem_line: the FEM breakage-path predictor");
        static const std::vector<std::pair<std::string, ElementType>> elements{
            {"q1", ElementType::q1},
            {"p1", ElementType::p1},
            {"q2", ElementType::q2},
            {"p2", ElementType::p2}};
        c.choice("element", s.crack.element, elements,
                 "q1: FE_Q(1) quadrilaterals; p1: linear triangles (the paper's); q2: FE_Q(2); "
                 "p2: quadratic triangles");
        static const std::vector<std::pair<std::string, MeshKind>> meshes{
            {"structured", MeshKind::structured}, {"unstructured", MeshKind::unstructured}};
        c.choice("mesh", s.crack.mesh, meshes, "mesh of each particle");
        c.integer("target_elements", s.crack.target_elements, closed(4, 1e6),
                  "elements per particle (the paper: about 120)");
        c.integer("cache_mb", s.crack.cache_mb, closed(0, 1e7),
                  "MB, memory budget of the per-particle crack models (xfem); least recently "
                  "used ones beyond it are rebuilt when needed, so results do not depend on it; "
                  "0 = unlimited");
        static const std::vector<std::pair<std::string, SupportScheme>> supports{
            {"statically_determinate", SupportScheme::statically_determinate},
            {"inertia_relief", SupportScheme::inertia_relief}};
        c.choice("support", s.crack.support, supports,
                 "statically_determinate: the paper's two constrained contacts; inertia_relief: "
                 "three rigid-body constraints, independent of the contacts");
        static const std::vector<std::pair<std::string, PlaneModel>> planes{
            {"stress", PlaneModel::stress}, {"strain", PlaneModel::strain}};
        c.choice("plane", s.crack.plane, planes, "plane stress or plane strain");
        static const std::vector<std::pair<std::string, CrackGrowth>> growths{
            {"critical_distance", CrackGrowth::critical_distance}, {"paper", CrackGrowth::paper}};
        c.choice("growth", s.crack.growth, growths,
                 "critical_distance: Hoek-Brown on the stress averaged over the material's "
                 "critical distance (from K_Ic), objective; paper: one element's stress starts a "
                 "crack and the cells around its tip grow it (depends on the mesh)");
        static const std::vector<std::pair<std::string, SecondFailure>> seconds{
            {"ignore", SecondFailure::ignore}, {"split", SecondFailure::split}};
        c.choice("second_failure", s.crack.second_failure, seconds,
                 "critical_distance: when a particle whose crack has stopped fails elsewhere: "
                 "ignore (the paper's one main crack; counted in summary.json) or split (that "
                 "failure is analysed alone; if its crack splits the particle, it breaks)");
      });

  r.table(
      "specimen",
      [&](Reader& p)
      {
        p.section("A rock-specimen test run by the crack solver alone, without DEM (the paper's "
                  "§3.4): the load P grows by load_step_kn until the specimen breaks or "
                  "max_load_kn is reached. The specimen is centred at [0, 0], y is the loading "
                  "axis. Uses [crack] (solver, mesh, element, target_elements, support, plane). "
                  "Without this table the scene is a DEM run.");
        SpecimenDef d;
        static const std::vector<std::pair<std::string, SpecimenTest>> tests{
            {"brazilian", SpecimenTest::brazilian},
            {"triaxial", SpecimenTest::triaxial},
            {"uniaxial", SpecimenTest::uniaxial},
            {"simple_shear", SpecimenTest::simple_shear}};
        p.choice("test", d.test, tests,
                 "brazilian: ASTM D3967 disk, diametral load; triaxial: confining pressure on "
                 "the sides, then axial load; uniaxial: axial load (with an optional flaw); "
                 "simple_shear: a grain sheared by two offset contacts (left half of the top face, "
                 "right half of the bottom one) whose forces are collinear",
                 true, true);
        std::string test;
        for (const auto& [n, t] : tests)
          if (t == d.test)
            test = n;
        p.text("material", d.material, "the specimen's material (a [[material]] name)");
        p.real("thickness_mm", d.thickness, kMillimetre, specimen_length_mm(),
               "out-of-plane thickness t (ASTM D3967: t / D = 0.5)");
        p.real(
            "load_step_kn", d.load_step, kKilonewton, positive(),
            "increment of the load P (brazilian: the diametral force; triaxial: the axial "
            "force above the confinement; uniaxial: the axial force; simple_shear: the tangential "
            "force of each contact, whose normal force is 2 height / width times it); BTS "
            "resolution = 2 load_step / (pi D t)");
        p.real("max_load_kn", d.max_load, kKilonewton, positive(),
               "the run stops at this load if the specimen has not broken");
        p.only_for({"brazilian"}, test);
        p.real("diameter_mm", d.diameter, kMillimetre, specimen_length_mm(),
               "diameter of the disk (circumscribed by the polygon)");
        p.integer("disk_sides", d.disk_sides, closed(3, 1000),
                  "sides of the regular polygon that models the disk (the paper: 20)");
        double rotation = d.disk_rotation;
        p.real("disk_rotation_deg", rotation, kDegree, closed(-360.0, 360.0),
               "turn of the polygon: 0 puts a vertex on the loaded diameter, 180 / disk_sides "
               "the middle of a side");
        d.disk_rotation = rotation;
        p.real("contact_arc_deg", d.contact_arc, kDegree, half_open(0.0, 180.0),
               "arc of contact of each loading jaw: each diametral force is spread uniformly "
               "over the boundary length arc x D / 2 centred on the loaded diameter; 0: point "
               "loads. ISRM's curved jaws (radius 1.5 R, allowed by ASTM D3967) touch about "
               "10 degrees at failure");
        p.only_for({"triaxial", "uniaxial", "simple_shear"}, test);
        p.real("width_mm", d.width, kMillimetre, specimen_length_mm(),
               "specimen width (along x; triaxial: the diameter, ASTM D7012)");
        p.real("height_mm", d.height, kMillimetre, specimen_length_mm(),
               "specimen height (along y, the loading axis; ASTM D7012: 2 x width)");
        p.only_for({"triaxial"}, test);
        p.real("confining_pressure_mpa", d.confining_pressure, kMPa, non_negative(),
               "lateral pressure on both sides (and on the ends), held while P grows");
        p.only_for({"simple_shear"}, test);
        p.real("normal_stress_mpa", d.normal_stress, kMPa, non_negative(),
               "an extra uniform compressive stress over the whole top and bottom faces");
        p.only_for({}, "");
        p.points("flaw_mm", d.flaw, kMillimetre,
                 "a pre-existing crack, as a polyline inside the specimen; the crack history "
                 "it starts from (default: none, intact)");
        p.points("probes_mm", d.probes, kMillimetre,
                 "points where the stress tensor is written to summary.json at every load step, "
                 "for the uncracked and the cracked specimen (default: none)");
        s.specimen = d;
      });

  r.table(
      "effects",
      [&](Reader& e)
      {
        e.section("Physical effects. Only the declared ones are simulated.");
        read_effect<GravityDef>(e, "gravity", s.effects.gravity, "Gravity.",
                                [](Reader& g, GravityDef& d) {
                                  g.vec2("acceleration_m_s2", d.acceleration, kMPerS2,
                                         "gravitational acceleration");
                                });
        read_effect<FrictionDef>(e, "friction", s.effects.friction, "Coulomb contact friction.",
                                 [](Reader& g, FrictionDef& d)
                                 {
                                   g.real("coefficient", d.coefficient, kOne, non_negative(),
                                          "friction coefficient mu (Table 2: 0.5)");
                                 });
        read_effect<LocalDampingDef>(
            e, "local_damping", s.effects.local_damping, "Cundall's local non-viscous damping.",
            [](Reader& g, LocalDampingDef& d)
            {
              g.real("coefficient", d.coefficient, kOne, half_open(0.0, 1.0),
                     "damping coefficient");
              g.choice("frame", d.frame,
                       {{"absolute", DampingFrame::absolute}, {"field", DampingFrame::field}},
                       "what the damping opposes: the particles' "
                       "velocity (absolute), or their velocity "
                       "relative to the boundary's homogeneous "
                       "deformation (field)");
            });
        read_effect<ViscousDampingDef>(e, "viscous_damping", s.effects.viscous_damping,
                                       "Viscous contact damping.",
                                       [](Reader& g, ViscousDampingDef& d) {
                                         g.real("ratio", d.ratio, kOne, closed(0.0, 1.0),
                                                "fraction of the critical contact damping");
                                       });
        read_effect<BreakageDef>(
            e, "breakage", s.effects.breakage, "Particle breakage (DEM-XFEM coupling).",
            [](Reader& g, BreakageDef& d)
            {
              g.real("interval_percent", d.interval_percent, kPercentKept, open_closed(0.0, 100.0),
                     "simulated time between two breakage rounds of a biaxial shear, in % of "
                     "the shear's duration -ln(1 - max strain) / rate (the paper's 0.4 % of "
                     "its DEM cycles, held as time because fragments shrink the time step)");
              double percent = d.min_fragment_fraction * 100.0;
              g.real(
                  "min_fragment_percent", percent, kPercentKept, half_open(0.0, 50.0),
                  "a split that leaves a fragment below this % of the parent's area is not made");
              d.min_fragment_fraction = percent / 100.0;
              g.real("min_diameter_mm", d.min_diameter, kMillimetre, positive(),
                     "particles with a smaller equivalent diameter are not analysed (they "
                     "would shrink the time step and the mesh without end)");
              static const std::vector<std::pair<std::string, ContactWidth>> widths{
                  {"crushing", ContactWidth::crushing},
                  {"overlap", ContactWidth::overlap},
                  {"point", ContactWidth::point}};
              g.choice("contact_width", d.contact_width, widths,
                       "the boundary length a contact force is spread over for the crack "
                       "solver: crushing, |F| / (t ucs), the width at which the contact's mean "
                       "pressure is the rock's strength (independent of the contact stiffness); "
                       "overlap, the DEM's overlap chord; point, none");
            });
      });

  r.table("output",
          [&](Reader& o)
          {
            o.section("What `rubble run` writes under --out.");
            o.boolean("polygons", s.output.polygons,
                      "particle polygons as particles.csv and particles.vtk (ParaView)");
            o.boolean("plots", s.output.plots, "PNG plots (Debian's python3-matplotlib)");
            o.reals(
                "force_network_strains_percent", s.output.force_network_strains, kPercent,
                closed(0.0, 100.0),
                "axial strains of a biaxial shear at which the contact-force network is written");
            o.reals("sieve_sizes_mm", s.output.sieve_sizes, kMillimetre, positive(),
                    "sieve set of the size distribution at start and end and of Marsal's "
                    "breakage factor Bg (2D: area as mass, equivalent-circle diameter as "
                    "size; default ISO 565 R20/3, 63 to 4 mm; empty: none)");
            o.reals("sub_circle_radius_fractions", s.output.sub_circle_radii, kOne,
                    open_closed(0.0, 1.0),
                    "radii of concentric sub-circles, fractions of the sample's equivalent "
                    "radius, whose average stress is written with the shear curves");
            o.real("trajectory_step_percent", s.output.trajectory_strain_step, kPercent,
                   closed(0.0, 100.0),
                   "axial strain between frames of the particle trajectories (0: none)");
          });
  r.finish();
}

// ---------------------------------------------------------------------------------------
// Checks across keys, with the location of the key at fault.

/// The confining pressure (Pa) that the stiffness ratio `key` is relative to: that of the
/// scene's biaxial_shear stages, which must agree; `fix` says what to do instead.
double ratio_pressure(const SceneDef& s, const std::string& key, const std::string& fix,
                      const std::string& here)
{
  double p = 0.0;
  for (const StageDef& st : s.stages)
  {
    if (st.type != StageType::biaxial_shear)
      continue;
    if (p > 0.0 && st.confining_pressure != p)
      throw Error(key + " needs one confining pressure, but the biaxial stages use " +
                      number_text(p / 1e6) + " and " + number_text(st.confining_pressure / 1e6) +
                      " MPa",
                  fix, here);
    p = st.confining_pressure;
  }
  if (p <= 0.0)
    throw Error(key + " is relative to the confining pressure of a biaxial_shear stage, and the "
                      "scene has none",
                fix, here);
  return p;
}

/// dem.normal_stiffness_ratio: k_n = kappa p t with p the confining pressure of the biaxial
/// stages (which must agree), given instead of dem.normal_stiffness_n_m.
void resolve_stiffness_ratio(const Context& ctx, SceneDef& s)
{
  const double kappa = s.dem.normal_stiffness_ratio;
  if (kappa <= 0.0)
    return;
  const std::string here = ctx.location_of("dem.normal_stiffness_ratio");
  if (ctx.locations.count("dem.normal_stiffness_n_m"))
    throw Error("dem.normal_stiffness_n_m and dem.normal_stiffness_ratio are both given",
                "give the contact stiffness one way: remove one of them (normal_stiffness_n_m "
                "is written at " +
                    ctx.location_of("dem.normal_stiffness_n_m") + ")",
                here);
  const double p =
      ratio_pressure(s, "dem.normal_stiffness_ratio",
                     "give the stiffness in N/m with dem.normal_stiffness_n_m instead", here);
  s.dem.normal_stiffness = kappa * p * s.dem.thickness;
  if (!ctx.locations.count("dem.tangential_stiffness_n_m"))
    s.dem.tangential_stiffness = s.dem.normal_stiffness;
}

/// dem.ring_stiffness_ratio: k_ring = kappa_ring p t, for the polygon engine's rubber ring.
void resolve_ring_stiffness(const Context& ctx, SceneDef& s)
{
  const double kappa = s.dem.ring_stiffness_ratio;
  if (kappa <= 0.0)
    return;
  const std::string here = ctx.location_of("dem.ring_stiffness_ratio");
  if (s.dem.engine != "polygon")
    throw Error("dem.ring_stiffness_ratio is a parameter of the polygon engine's ring, but the "
                "engine is " +
                    s.dem.engine,
                "remove dem.ring_stiffness_ratio, or set dem.engine = \"polygon\"", here);
  if (s.boundary.type != BoundaryType::rubber_ring)
    throw Error("dem.ring_stiffness_ratio is given, but the boundary is not the rubber ring",
                "remove dem.ring_stiffness_ratio, or set [boundary] type = \"rubber_ring\"", here);
  const double p = ratio_pressure(s, "dem.ring_stiffness_ratio",
                                  "remove dem.ring_stiffness_ratio (the ring then prescribes the "
                                  "boundary particles' velocity)",
                                  here);
  s.dem.ring_stiffness = kappa * p * s.dem.thickness;
  if (s.dem.ring_stiffness > s.dem.normal_stiffness)
    throw Error("the ring's stiffness (" + number_text(s.dem.ring_stiffness) +
                    " N/m) is above the contacts' (" + number_text(s.dem.normal_stiffness) +
                    " N/m); the time step is set by the contacts",
                "give dem.ring_stiffness_ratio at most k_n / (p t) = " +
                    number_text(s.dem.normal_stiffness / (p * s.dem.thickness)),
                here);
}

void check_scene(const Context& ctx, const SceneDef& s)
{
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.materials.size(); ++i)
  {
    const std::string path = "material[" + std::to_string(i) + "].name";
    if (!names.insert(s.materials[i].name).second)
      throw Error("two materials are called '" + s.materials[i].name + "'",
                  "give every [[material]] its own name", ctx.location_of(path));
  }
  if (s.specimen)
  {
    if (s.material_index(s.specimen->material) < 0)
      throw Error("specimen.material '" + s.specimen->material + "' is not a defined material",
                  "define it with [[material]] name = \"" + s.specimen->material +
                      "\", or use one of the defined names",
                  ctx.location_of("specimen.material"));
    if (!s.stages.empty() || s.effects.breakage)
      throw Error("a specimen scene has no DEM: it cannot have loading stages or breakage",
                  "remove the [[stage]] tables and [effects.breakage], or the [specimen] table",
                  ctx.location_of("specimen.test"));
    if (s.specimen->max_load < s.specimen->load_step)
      throw Error("specimen.max_load_kn is smaller than specimen.load_step_kn",
                  "make max_load_kn >= load_step_kn", ctx.location_of("specimen.max_load_kn"));
    // Each load step is at least one crack analysis (milliseconds to seconds).
    const double steps = s.specimen->max_load / s.specimen->load_step;
    if (!(steps <= kMaxSpecimenLoadSteps))
      throw Error(
          "specimen.max_load_kn / specimen.load_step_kn = " + number_text(steps) +
              " load steps, more than " + number_text(kMaxSpecimenLoadSteps),
          "make load_step_kn larger or max_load_kn smaller",
          ctx.location_of(ctx.location_of("specimen.load_step_kn").rfind("--set", 0) == 0 &&
                                  ctx.location_of("specimen.max_load_kn").rfind("--set", 0) != 0
                              ? "specimen.load_step_kn"
                              : "specimen.max_load_kn"));
    return; // a specimen scene has no particles
  }
  if (s.material_index(s.particles.material) < 0)
    throw Error("particles.material '" + s.particles.material + "' is not a defined material",
                "define it with [[material]] name = \"" + s.particles.material +
                    "\", or use one of the defined names",
                ctx.location_of("particles.material"));
  for (std::size_t i = 0; i < s.particles.explicit_particles.size(); ++i)
  {
    const std::string& m = s.particles.explicit_particles[i].material;
    if (!m.empty() && s.material_index(m) < 0)
      throw Error("material '" + m + "' is not defined", "define it with [[material]]",
                  ctx.location_of("particles.polygon[" + std::to_string(i) + "].material"));
  }
  const ParticleSetDef& p = s.particles;
  if (p.source == ParticleSource::generator)
  {
    if (p.shape.edges_max < p.shape.edges_min)
      throw Error("particles.edges_max is smaller than particles.edges_min",
                  "make edges_max >= edges_min", ctx.location_of("particles.edges_max"));
    if (p.shape.aspect_ratio_max < p.shape.aspect_ratio_min)
      throw Error("particles.aspect_ratio_max is smaller than particles.aspect_ratio_min",
                  "make aspect_ratio_max >= aspect_ratio_min",
                  ctx.location_of("particles.aspect_ratio_max"));
    try
    {
      validate_grading(p.grading);
    }
    catch (const Error& e)
    {
      throw e.located_at(ctx.location_of("particles.grading[0].diameter_mm"));
    }
  }
  else if (p.explicit_particles.empty())
    throw Error("particles.source is \"explicit\" but no [[particles.polygon]] is given",
                "add [[particles.polygon]] tables with vertices_m",
                ctx.location_of("particles.source"));

  if (!s.stages.empty() && s.boundary.type == BoundaryType::none)
    throw Error("the scene has loading stages but no boundary to apply them",
                "add [boundary] with type = \"rubber_ring\" or \"servo_walls\"",
                ctx.location_of("stage[0].type"));
  for (std::size_t i = 0; i < s.stages.size(); ++i)
  {
    const std::string stage = "stage[" + std::to_string(i) + "].";
    if (s.stages[i].type == StageType::hydrostatic && s.stages[i].area_rate_inertial_number > 0.0 &&
        ctx.locations.count(stage + "unbalanced_force_ratio"))
      throw Error("stage " + std::to_string(i + 1) +
                      " is hydrostatic and ends when its area is constant; its "
                      "unbalanced_force_ratio would not be used",
                  "remove unbalanced_force_ratio, or add area_rate_inertial_number = 0 to end "
                  "the stage on a static state instead",
                  ctx.location_of(stage + "unbalanced_force_ratio"));
  }
  for (std::size_t i = 0; i < s.stages.size(); ++i)
    if (s.stages[i].friction >= 0.0 && !s.effects.friction)
      throw Error("stage " + std::to_string(i + 1) +
                      " sets a friction coefficient, but the scene has no friction",
                  "declare [effects.friction] coefficient = ..., or remove the stage's friction",
                  ctx.location_of("stage[" + std::to_string(i) + "].friction"));
}

// ---------------------------------------------------------------------------------------
// Command-line overrides: --set key.path=value

struct PathSegment
{
  std::string name;
  long index = -1; ///< array element, or -1
};

std::vector<PathSegment> parse_path(const std::string& path, const std::string& spec)
{
  const std::string fix = "write --set key.path=value, e.g. --set dem.engine=box2d or "
                          "--set stage[1].pressure_mpa=2";
  std::vector<PathSegment> out;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '.'))
  {
    PathSegment seg;
    const std::size_t open = part.find('[');
    seg.name = part.substr(0, open);
    if (open != std::string::npos)
    {
      const std::size_t close = part.find(']', open);
      if (close == std::string::npos || close + 1 != part.size())
        throw Error("cannot read the key path '" + path + "'", fix, "--set " + spec);
      try
      {
        seg.index = std::stol(part.substr(open + 1, close - open - 1));
      }
      catch (const std::exception&)
      {
        throw Error("cannot read the index in '" + part + "'", fix, "--set " + spec);
      }
      if (seg.index < 0)
        throw Error("negative index in '" + part + "'", fix, "--set " + spec);
    }
    if (seg.name.empty())
      throw Error("empty key in the path '" + path + "'", fix, "--set " + spec);
    out.push_back(seg);
  }
  if (out.empty())
    throw Error("no key path before '='", fix, "--set " + spec);
  return out;
}

void check_characters(const std::string& text, const std::string& source_name);

void insert_value(toml::table& t, const std::string& key, const std::string& value)
{
  // The value is TOML; a bare word that TOML cannot read is a string. What the character
  // check refuses TOML cannot read either, and toml++ must not see it (check_characters).
  toml::table parsed;
  try
  {
    check_characters("v = " + value, "--set " + key);
  }
  catch (const Error&)
  {
    t.insert_or_assign(key, value);
    return;
  }
  try
  {
    parsed = toml::parse("v = " + value);
  }
  catch (const toml::parse_error&)
  {
    t.insert_or_assign(key, value);
    return;
  }
  const toml::node& n = *parsed.get("v");
  if (auto s = n.as_string())
    t.insert_or_assign(key, s->get());
  else if (auto i = n.as_integer())
    t.insert_or_assign(key, i->get());
  else if (auto f = n.as_floating_point())
    t.insert_or_assign(key, f->get());
  else if (auto b = n.as_boolean())
    t.insert_or_assign(key, b->get());
  else if (auto a = n.as_array())
    t.insert_or_assign(key, *a);
  else if (auto tb = n.as_table())
    t.insert_or_assign(key, *tb);
  else
    t.insert_or_assign(key, value);
}

void apply_override(Context& ctx, toml::table& root, const std::string& spec)
{
  const std::size_t eq = spec.find('=');
  if (eq == std::string::npos)
    throw Error("'" + spec + "' has no '='",
                "write --set key.path=value, e.g. --set dem.engine=box2d", "--set " + spec);
  const std::string path = spec.substr(0, eq);
  const std::string value = spec.substr(eq + 1);
  const std::vector<PathSegment> segs = parse_path(path, spec);

  toml::table* cur = &root;
  std::string full;
  for (std::size_t k = 0; k < segs.size(); ++k)
  {
    const PathSegment& seg = segs[k];
    full += (full.empty() ? "" : ".") + seg.name;
    const bool last = k + 1 == segs.size();
    if (last && seg.index < 0)
    {
      insert_value(*cur, seg.name, value);
      ctx.overrides[full] = "--set " + spec;
      return;
    }
    if (seg.index >= 0)
    {
      toml::array* a = cur->get_as<toml::array>(seg.name);
      if (!a || !a->is_array_of_tables())
        throw Error("'" + full + "' is not an array of tables in the scene",
                    "only existing [[" + full + "]] entries can be addressed by index",
                    "--set " + spec);
      if (static_cast<std::size_t>(seg.index) >= a->size())
        throw Error("'" + full + "[" + std::to_string(seg.index) +
                        "]' does not exist: the "
                        "scene has " +
                        std::to_string(a->size()) + " [[" + full + "]] entries",
                    "count from 0", "--set " + spec);
      if (last)
        throw Error("a whole array element cannot be replaced", "set one of its keys instead",
                    "--set " + spec);
      full += "[" + std::to_string(seg.index) + "]";
      cur = a->get(static_cast<std::size_t>(seg.index))->as_table();
      continue;
    }
    toml::node* n = cur->get(seg.name);
    if (!n)
    {
      cur->insert(seg.name, toml::table{});
      n = cur->get(seg.name);
      ctx.overrides[full] = "--set " + spec;
    }
    if (!n->is_table())
      throw Error("'" + full + "' is not a table, so it has no key '" + segs[k + 1].name + "'",
                  "check the key path with `rubble help scene`", "--set " + spec);
    cur = n->as_table();
  }
}

/// An ASCII letter or digit, '_', '-' or '+': a character of a bare key or of a number.
bool word_character(char c)
{
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '+';
}

/// Refuses what toml++ 3.3 mishandles before it sees it, at the line and column (bytes) of
/// the character. Reason (found by scripts/fuzz): its parser asserts on a raw control
/// character where a key starts ("[[\v"), and reaches __builtin_unreachable for some
/// non-ASCII characters where it looks for whitespace (U+00A1-U+0499, U+2E36-U+322F, e.g.
/// "key = 1 \u00a7"), also after a backslash in a basic string ("\\\u00a7"). TOML allows
/// none of these: raw control characters only as tab, LF, CR (toml.io v1.0.0), non-ASCII only
/// inside strings and comments (bare keys are ASCII), and a backslash only before b t n f r
/// " \ u U (and, in a multi-line basic string, before whitespace that ends the line).
void check_characters(const std::string& text, const std::string& source_name)
{
  enum class In
  {
    code,
    comment,
    basic,
    literal,
    multiline_basic,
    multiline_literal
  };
  In in = In::code;
  std::size_t line = 1, column = 1;
  auto at = [&](std::size_t i, const char* three) { return text.compare(i, 3, three) == 0; };
  auto fail = [&](const std::string& what, const std::string& fix)
  {
    throw Error("TOML syntax: " + what, fix,
                source_name + ":" + std::to_string(line) + ":" + std::to_string(column));
  };
  // A multi-line string closes at the last three of a run of up to five quotes at i (one or
  // two quotes may end its text, as in TOML's """a"""" ): moves i to the run's last quote.
  auto skip_closing_run = [&](std::size_t& i, char quote)
  {
    std::size_t run = 3;
    while (run < 5 && i + run < text.size() && text[i + run] == quote)
      ++run;
    i += run - 1;
    column += run - 1;
  };
  // The character after a backslash at i in a basic string: one of TOML's escapes, or (in a
  // multi-line basic string) whitespace of a line-ending backslash.
  auto check_escape = [&](std::size_t i, bool multiline)
  {
    const char n = i + 1 < text.size() ? text[i + 1] : '\0';
    const bool escape =
        n != '\0' && std::string_view("btnfr\"\\uU").find(n) != std::string_view::npos;
    const bool line_end = multiline && (n == ' ' || n == '\t' || n == '\r' || n == '\n');
    if (!escape && !line_end)
      fail("an invalid escape sequence in a string (a backslash not followed by b, t, n, f, r, "
           "\", \\, u or U)",
           "write a backslash as \\\\, or put the text in single quotes (a literal string)");
  };
  for (std::size_t i = 0; i < text.size(); ++i, ++column)
  {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\r' && c != '\n') || c == 0x7f)
    {
      char code[8];
      std::snprintf(code, sizeof code, "%02X", static_cast<unsigned>(c));
      fail(std::string("a control character (U+00") + code + ") is not allowed in a scene",
           "remove it; a scene is plain text (tabs and line ends only)");
    }
    if (c == '\n')
    {
      ++line;
      column = 0;
      if (in == In::comment || in == In::basic || in == In::literal)
        in = In::code;
      continue;
    }
    switch (in)
    {
    case In::code:
      if (c == '#')
        in = In::comment;
      else if ((c == '"' || c == '\'') && i > 0 && word_character(text[i - 1]))
        // "0r's" is no string (TOML's strings start after '=', '[', ',', '{', '.' or
        // whitespace); toml++ would read on past its error as code, into what this check
        // took for a string's text (found by the fuzz stage: U+00A7 there is UB).
        fail("a quote inside a bare word (a key or a number cannot contain quotes)",
             "put '=' or a space before a string, or quote the whole key");
      else if (c == '"')
      {
        in = at(i, "\"\"\"") ? In::multiline_basic : In::basic;
        if (in == In::multiline_basic)
          i += 2, column += 2;
      }
      else if (c == '\'')
      {
        in = at(i, "\'\'\'") ? In::multiline_literal : In::literal;
        if (in == In::multiline_literal)
          i += 2, column += 2;
      }
      else if (c >= 0x80)
        fail("a non-ASCII character outside a string or a comment",
             "keys are ASCII letters, digits, '_' and '-'; put other text in double quotes");
      break;
    case In::comment:
      break;
    case In::basic:
      if (c == '\\')
        check_escape(i, false), ++i, ++column;
      else if (c == '"')
        in = In::code;
      break;
    case In::literal:
      if (c == '\'')
        in = In::code;
      break;
    case In::multiline_basic:
      if (c == '\\')
        check_escape(i, true);
      if (c == '\\' && i + 1 < text.size() && text[i + 1] != '\n')
        ++i, ++column;
      else if (at(i, "\"\"\""))
        in = In::code, skip_closing_run(i, '"');
      break;
    case In::multiline_literal:
      if (at(i, "\'\'\'"))
        in = In::code, skip_closing_run(i, '\'');
      break;
    }
  }
}

/// 1: at most this many errors in one report (a file of a different format would otherwise
/// print one line per key).
constexpr std::size_t kMaxReportedErrors = 20;

/// One error naming every error of single keys found (`errors`, at least one), in file order
/// (line, column; --set locations after the file's): the first is the error's problem, hint
/// and location; the others follow in its hint, each in the same `where: error: ...` form, up
/// to kMaxReportedErrors in all, then how many were left out.
Error combined_error(const std::vector<Error>& errors)
{
  std::vector<const Error*> all;
  for (const Error& e : errors)
    all.push_back(&e);
  // In the order of the file (line, column); --set locations after the file's.
  auto position = [](const Error* e)
  {
    const std::string& w = e->where();
    const std::size_t c2 = w.rfind(':');
    const std::size_t c1 =
        c2 == std::string::npos || c2 == 0 ? std::string::npos : w.rfind(':', c2 - 1);
    if (c1 == std::string::npos)
      return std::pair<long, long>{std::numeric_limits<long>::max(), 0};
    try
    {
      return std::pair<long, long>{std::stol(w.substr(c1 + 1, c2 - c1 - 1)),
                                   std::stol(w.substr(c2 + 1))};
    }
    catch (const std::exception&)
    {
      return std::pair<long, long>{std::numeric_limits<long>::max(), 0};
    }
  };
  std::stable_sort(all.begin(), all.end(),
                   [&](const Error* a, const Error* b) { return position(a) < position(b); });
  const Error& first = *all.front();
  std::string hint = first.hint();
  const std::size_t shown = std::min(all.size(), kMaxReportedErrors);
  for (std::size_t i = 1; i < shown; ++i)
    hint += std::string("\n") + all[i]->what();
  if (all.size() > shown)
    hint += "\n(" + std::to_string(all.size() - shown) + " more errors not shown)";
  return Error(first.problem(), hint, first.where());
}

SceneDef read(toml::table& root, Context& ctx, const std::vector<std::string>& overrides)
{
  // In place: a copied toml::table loses the source positions that error messages need.
  for (const std::string& o : overrides)
    apply_override(ctx, root, o);
  SceneDef scene;
  read_scene_keys(ctx, &root, scene);
  if (!ctx.errors.empty())
    throw combined_error(ctx.errors);
  // Checks across keys only on a scene whose every key was read: on a value left at its
  // default by an error they would report a mistake the user did not make. They stop at the
  // first.
  check_scene(ctx, scene);
  resolve_stiffness_ratio(ctx, scene);
  resolve_ring_stiffness(ctx, scene);
  scene.source = ctx.file;
  scene.locations = ctx.locations;
  return scene;
}

} // namespace

SceneDef read_scene_string(const std::string& text, const std::string& source_name,
                           const std::vector<std::string>& overrides)
{
  Context ctx;
  ctx.file = source_name;
  check_characters(text, source_name);
  toml::table parsed;
  try
  {
    parsed = toml::parse(text, source_name);
  }
  catch (const toml::parse_error& e)
  {
    const auto& b = e.source().begin;
    throw Error("TOML syntax: " + std::string(e.description()),
                "fix the syntax at that position (https://toml.io describes TOML)",
                source_name + ":" + std::to_string(b.line) + ":" + std::to_string(b.column));
  }
  // An empty file is more likely a mistake (a wrong path, a truncated copy) than a wish for
  // 200 grains of defaults.
  if (parsed.empty())
    throw Error("the scene is empty (no keys, at most comments)",
                "start from examples/quickstart.toml, or write at least one table such as "
                "[particles] or [specimen]",
                source_name + ":1:1");
  return read(parsed, ctx, overrides);
}

SceneDef read_scene_file(const std::string& path, const std::vector<std::string>& overrides)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error("cannot open the scene file '" + path + "'",
                "check the path; scenes are TOML files such as examples/quickstart.toml", path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return read_scene_string(buffer.str(), path, overrides);
}

std::vector<SceneTableDoc> scene_tables()
{
  Context ctx;
  ctx.describe = true;
  SceneDef scene;
  read_scene_keys(ctx, nullptr, scene);
  return ctx.reference;
}

} // namespace rubble::io
