// SPDX-License-Identifier: BSD-3-Clause
// The one error type of the Core. Every error a user can meet is an
// imu::Error (or one of its kinds: bids::Error, calib::CalibrationError,
// skeleton::SkeletonError, live::DriverError, jsontext::ParseError,
// io::FileError), so the VTK adapters catch them all the same way. what() is
// the whole message as the user reads it; where a file, a line and a column
// are known they are there as well, and message() is the sentence without
// them.
#ifndef imu_Error_h
#define imu_Error_h

#include <cstddef>
#include <stdexcept>
#include <string>

namespace imu
{

class Error : public std::runtime_error
{
public:
  /// A message without a place.
  explicit Error(const std::string& message);
  /// "file:line:column: message", the line and column left out where 0.
  static Error at(
    const std::string& file, std::size_t line, std::size_t column, const std::string& message);
  /// `what` is the message as shown (with its place); `message` the sentence alone.
  Error(const std::string& what, const std::string& file, std::size_t line, std::size_t column,
    const std::string& message);

  /// The file at fault (empty when none).
  const std::string& file() const { return this->File; }
  /// 1-based line and column in it (0 when not known).
  std::size_t line() const { return this->Line; }
  std::size_t column() const { return this->Column; }
  /// The sentence without the place.
  const std::string& message() const { return this->Message; }

private:
  std::string File;
  std::size_t Line = 0;
  std::size_t Column = 0;
  std::string Message;
};

} // namespace imu

#endif
