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

} // namespace imu
