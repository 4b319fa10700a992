// SPDX-License-Identifier: BSD-3-Clause
// The few POSIX socket steps the TCP drivers and their emulators share,
// written by hand over the system calls (no packaged library is worth a
// dependency for these): every socket non-blocking, every wait a poll() with
// a bound, and an optional wake descriptor so that a stop() interrupts a wait.
#ifndef imu_live_Socket_h
#define imu_live_Socket_h

#include <string>

namespace imu
{
namespace live
{
namespace net
{

/// Thrown when a byte on the wake descriptor interrupts a wait (a stop()).
struct Interrupted
{
};

/// Milliseconds for poll(): `seconds` rounded up, at least 0, at most a day.
int pollMs(double seconds);
/// Closes fd when it is open and sets it to -1.
void closeFd(int& fd);
/// O_NONBLOCK on fd; false when fcntl fails.
bool setNonBlocking(int fd);
/// A non-blocking, close-on-exec pipe (a wake pipe); false on failure.
bool makePipe(int fds[2]);
/// Connects to host:port within timeout seconds; returns the (non-blocking)
/// socket or -1 with the reason in error. A byte on wakeFd ends the wait
/// (throws Interrupted).
int connectTcp(
  const std::string& host, int port, double timeout, std::string& error, int wakeFd = -1);
/// Sends all bytes within timeout seconds; false on error or timeout.
bool sendAll(int fd, const std::string& data, double timeout);
/// A listening socket on 127.0.0.1 at `port` (0: the system chooses, and
/// `port` is set to it); -1 on failure.
int listenLoopback(int& port);

} // namespace net
} // namespace live
} // namespace imu

#endif
