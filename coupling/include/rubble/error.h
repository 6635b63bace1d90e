#pragma once
/// @file
/// The one error type that reaches users.
///
/// Two tiers, as in deal.II and MFEM: `assert` for our own programming errors (debug builds),
/// and `rubble::Error` for everything a user can cause (always on). An `Error` says what is
/// wrong, where (file:line:column for scenes, or the API call), and how to fix it. The command
/// line prints it and exits with status 2.

#include <stdexcept>
#include <string>

namespace rubble
{

class Error : public std::runtime_error
{
public:
  /// @param problem what is wrong, one sentence, no trailing period needed.
  /// @param hint    what the user should do about it (may be empty).
  /// @param where   where it is: "scene.toml:12:5", "ConvexPolygon", "--set dem.engine".
  explicit Error(std::string problem, std::string hint = {}, std::string where = {});

  const std::string& problem() const noexcept { return problem_; }
  const std::string& hint() const noexcept { return hint_; }
  const std::string& where() const noexcept { return where_; }

  /// The same error, located at `where` (replaces a previous location).
  Error located_at(std::string where) const;

private:
  std::string problem_;
  std::string hint_;
  std::string where_;
};

/// Throws `Error(problem, hint, where)` unless `condition` holds. Always on.
inline void require(bool condition, const std::string& problem, const std::string& hint = {},
                    const std::string& where = {})
{
  if (!condition)
    throw Error(problem, hint, where);
}

} // namespace rubble
