// SPDX-License-Identifier: BSD-3-Clause
// Test support: run a piece of a test in a forked child under a file-size
// limit (RLIMIT_FSIZE, standing in for a full disk: writes beyond it fail
// with EFBIG; SIGXFSZ is ignored so they return an error instead of killing
// the child), and get back the text it reports.
#ifndef imu_tests_ChildProcess_h
#define imu_tests_ChildProcess_h

#include <csignal>
#include <cstdint>
#include <functional>
#include <string>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace imu_test
{

/// Runs `body` in a child process whose files may not grow beyond
/// `maxFileBytes`; returns what `body` returned ("(child failed)" when the
/// child did not end normally).
inline std::string inChildWithFileSizeLimit(
  std::uint64_t maxFileBytes, const std::function<std::string()>& body)
{
  int fds[2];
  if (::pipe(fds) != 0)
  {
    return "(no pipe)";
  }
  const pid_t pid = ::fork();
  if (pid < 0)
  {
    return "(no fork)";
  }
  if (pid == 0)
  {
    ::close(fds[0]);
    std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit rl;
    rl.rlim_cur = rl.rlim_max = static_cast<rlim_t>(maxFileBytes);
    ::setrlimit(RLIMIT_FSIZE, &rl);
    const std::string text = body();
    (void)!::write(fds[1], text.data(), text.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string text;
  char buf[512];
  ssize_t r;
  while ((r = ::read(fds[0], buf, sizeof(buf))) > 0)
  {
    text.append(buf, static_cast<std::size_t>(r));
  }
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? text : "(child failed)";
}

} // namespace imu_test

#endif
