// SPDX-License-Identifier: BSD-3-Clause
// POSIX socket helpers of the TCP drivers and emulators (imu/live/Socket.h).
#include "imu/live/Socket.h"

#include "imu/live/Live.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <unistd.h>

namespace imu
{
namespace live
{
namespace net
{

int pollMs(double seconds)
{
  if (!(seconds > 0.0))
  {
    return 0;
  }
  const double ms = std::ceil(seconds * 1000.0);
  return ms > 60000.0 ? 60000 : static_cast<int>(ms);
}

void closeFd(int& fd)
{
  if (fd >= 0)
  {
    ::close(fd);
    fd = -1;
  }
}

bool setNonBlocking(int fd)
{
  const int flags = ::fcntl(fd, F_GETFL, 0);
  return flags >= 0 && ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

bool makePipe(int fds[2])
{
  if (::pipe(fds) != 0)
  {
    return false;
  }
  for (int i = 0; i < 2; ++i)
  {
    ::fcntl(fds[i], F_SETFD, FD_CLOEXEC);
    setNonBlocking(fds[i]);
  }
  return true;
}

/// Connects to host:port within timeout seconds; returns the (non-blocking)
/// socket or -1 with the reason in error.
int connectTcp(const std::string& host, int port, double timeout, std::string& error, int wakeFd)
{
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  const int rc = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &found);
  if (rc != 0)
  {
    error = ::gai_strerror(rc);
    return -1;
  }
  int result = -1;
  error = "no address";
  for (addrinfo* a = found; a && result < 0; a = a->ai_next)
  {
    int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0)
    {
      error = std::strerror(errno);
      continue;
    }
    setNonBlocking(fd);
    int r = ::connect(fd, a->ai_addr, a->ai_addrlen);
    if (r != 0 && errno == EINPROGRESS)
    {
      pollfd p[2] = { { fd, POLLOUT, 0 }, { wakeFd, POLLIN, 0 } };
      r = ::poll(p, wakeFd >= 0 ? 2 : 1, pollMs(timeout));
      if (wakeFd >= 0 && (p[1].revents & POLLIN))
      {
        closeFd(fd);
        ::freeaddrinfo(found);
        throw Interrupted();
      }
      if (r == 0)
      {
        error = "timed out after " + std::to_string(timeout).substr(0, 4) + " s";
        closeFd(fd);
        continue;
      }
      int soError = 0;
      socklen_t len = sizeof(soError);
      if (r < 0 || ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &soError, &len) != 0 || soError != 0)
      {
        error = std::strerror(r < 0 ? errno : soError);
        closeFd(fd);
        continue;
      }
      r = 0;
    }
    if (r != 0)
    {
      error = std::strerror(errno);
      closeFd(fd);
      continue;
    }
    int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    result = fd;
  }
  ::freeaddrinfo(found);
  return result;
}

/// Sends all bytes within timeout seconds; false on error or timeout.
bool sendAll(int fd, const std::string& data, double timeout)
{
  const double deadline = hostNow() + timeout;
  std::size_t sent = 0;
  while (sent < data.size())
  {
    const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n > 0)
    {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR)
    {
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
    {
      const double left = deadline - hostNow();
      if (left <= 0)
      {
        return false;
      }
      pollfd p{ fd, POLLOUT, 0 };
      if (::poll(&p, 1, pollMs(left)) < 0 && errno != EINTR)
      {
        return false;
      }
      continue;
    }
    return false;
  }
  return true;
}

int listenLoopback(int& port)
{
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0)
  {
    return -1;
  }
  int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof(a);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 || ::listen(fd, 8) != 0 ||
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0)
  {
    ::close(fd);
    return -1;
  }
  setNonBlocking(fd);
  port = ntohs(a.sin_port);
  return fd;
}

} // namespace net
} // namespace live
} // namespace imu
