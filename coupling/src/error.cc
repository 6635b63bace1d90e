#include "rubble/error.h"

namespace rubble
{
namespace
{
std::string compose(const std::string& problem, const std::string& hint, const std::string& where)
{
  std::string message;
  if (!where.empty())
    message += where + ": ";
  message += "error: " + problem;
  if (!hint.empty())
    message += "\n  fix: " + hint;
  return message;
}
} // namespace

Error::Error(std::string problem, std::string hint, std::string where)
    : std::runtime_error(compose(problem, hint, where)), problem_(std::move(problem)),
      hint_(std::move(hint)), where_(std::move(where))
{
}

Error Error::located_at(std::string where) const
{
  return Error(problem_, hint_, std::move(where));
}

} // namespace rubble
