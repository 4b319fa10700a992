// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/Error.h"

namespace imu
{

Error::Error(const std::string& message)
  : std::runtime_error(message)
  , Message(message)
{
}

Error::Error(const std::string& what, const std::string& file, std::size_t line, std::size_t column,
  const std::string& message)
  : std::runtime_error(what)
  , File(file)
  , Line(line)
  , Column(column)
  , Message(message)
{
}

Error Error::at(
  const std::string& file, std::size_t line, std::size_t column, const std::string& message)
{
  return Error(file + (line ? ":" + std::to_string(line) : "") +
      (column ? ":" + std::to_string(column) : "") + ": " + message,
    file, line, column, message);
}

} // namespace imu
