// SPDX-License-Identifier: BSD-3-Clause
// imu_trigno_emulator: a command-line Delsys Trigno Control Utility emulator
// (imu::live::TrignoEmulator, Core/src/testing/TrignoEmulator.h), so that the Trigno mode of the
// IMU Base Station can be tried without the hardware, and scripts can test it.
// It prints "command C aux A emg E" (the TCP ports) on one line of stdout,
// flushes, and serves until its duration ends, SIGINT/SIGTERM, or (with
// --watch-stdin) its standard input closes.
//
// The emulator library listens on loopback ports chosen by the OS. To offer
// fixed ports (e.g. the SDK's 50040/50041/50042, so ParaView's defaults work)
// or another address, this tool relays each chosen port to the emulator's
// port (hand-written: a poll()-driven byte relay, one connection pair per
// port, closed together so the emulator's "drop" fault reaches the client).
#include "imu/live/trigno/Trigno.h"

#include "TrignoEmulator.h"

#include <arpa/inet.h>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <set>
#include <stdexcept>
#include <string>
#include <sys/socket.h>
#include <unistd.h>
#include <vector>

namespace
{

volatile std::sig_atomic_t QuitSignal = 0;

void onSignal(int sig)
{
  QuitSignal = sig;
}

const char* const Usage =
  "Usage: imu_trigno_emulator [options]\n"
  "\n"
  "Emulates the TCP server of a Delsys Trigno Control Utility (the thesis's base\n"
  "station) so a lab can try the Delsys Trigno driver of ParaView's IMU Base Station\n"
  "(Driver = Delsys Trigno) without the hardware. It answers the SDK's commands\n"
  "(START, STOP, SENSOR n PAIRED?, FRAME INTERVAL?, ...) and streams deterministic\n"
  "accelerometer frames on the auxiliary port: for frame k and sensor slot n,\n"
  "x = (k mod 4096) / 64 g, y = n / 16 g, z = -1 g (float32, little-endian by default).\n"
  "Unpaired slots send zeros; the EMG port sends 16 zeros per frame.\n"
  "\n"
  "On start it prints one line on standard output and flushes it:\n"
  "  command <port> aux <port> emg <port>\n"
  "then serves until the duration ends, SIGINT or SIGTERM, or standard input\n"
  "closes (with --watch-stdin). On exit it prints the frames sent on stderr.\n"
  "\n"
  "Options:\n"
  "  --paired LIST         sensor slots (1..16) answering PAIRED? YES, e.g. 1,2,5 or 1-4\n"
  "                        (default 1,2,3)\n"
  "  --rate HZ             auxiliary frames per second, (0, 100000] (default 148.148148148148,\n"
  "                        a legacy Trigno: 2 samples per 13.5 ms frame)\n"
  "  --port N              command port; the aux and EMG ports are N+2 and N+1 as on a real\n"
  "                        station (50040 gives 50040/50042/50041). 0 (default): ports chosen\n"
  "                        by the system, as printed\n"
  "  --listen ADDRESS      with --port: IPv4 address to listen on (default 127.0.0.1;\n"
  "                        0.0.0.0 lets another computer connect)\n"
  "  --sensor-type C       answer to SENSOR n TYPE? (one letter, default D)\n"
  "  --big-endian          start with big-endian data (a client's ENDIAN command changes it)\n"
  "  --legacy              an older server: INVALID COMMAND to FRAME INTERVAL?, MAX SAMPLES AUX?,\n"
  "                        BACKWARDS COMPATIBILITY and UPSAMPLE\n"
  "  --imu                 Trigno IM / Avanti sensors: the aux port carries the IM frames, 9 "
  "floats\n"
  "                        per sensor (acc g, gyro deg/s, mag uT; the driver's IMU layout, SDK\n"
  "                        port 50044; with --port the aux port is still N+2)\n"
  "  --subject             with --imu: stream the virtual subject (task A, 10 repetitions,\n"
  "                        slot n on the n-th of the thesis's tracked points) instead of the\n"
  "                        test generator, so the live path reaches the skeleton\n"
  "  --duration S          stop after S seconds (default 0: until a signal or stdin closes)\n"
  "  --watch-stdin         stop when standard input reaches end of file (a parent that dies\n"
  "                        takes the emulator with it)\n"
  "Faults (each fires once):\n"
  "  --drop-after N        close every client connection right after frame N\n"
  "  --stall-after N       send nothing for --stall-seconds (default 2) after frame N\n"
  "  --stall-seconds S\n"
  "  --short-frame-after N send only --short-bytes (default 7) bytes of frame N+1, then close\n"
  "  --short-bytes B\n"
  "  --garbage-reply PREFIX  answer the next command starting with PREFIX with garbage bytes\n"
  "  -h, --help            this text\n"
  "\n"
  "Exit code: 0 after a normal stop, 2 on a bad option, 1 on another error.\n";

[[noreturn]] void badOption(const std::string& message)
{
  std::fprintf(stderr, "imu_trigno_emulator: %s (see --help)\n", message.c_str());
  std::exit(2);
}

/// Parses an unsigned decimal integer; the whole text must be digits.
unsigned long long parseUnsigned(const std::string& text, const std::string& option)
{
  if (text.empty() || text.size() > 19 || text.find_first_not_of("0123456789") != std::string::npos)
  {
    badOption(option + " wants a non-negative integer, not \"" + text + "\"");
  }
  return std::strtoull(text.c_str(), nullptr, 10);
}

/// Parses a finite decimal number; the whole text must be the number.
double parseDouble(const std::string& text, const std::string& option)
{
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno != 0 || !(v == v) || v > 1e300 ||
    v < -1e300)
  {
    badOption(option + " wants a number, not \"" + text + "\"");
  }
  return v;
}

/// "1,2,5" or "1-4,9": sensor slots 1..16.
std::set<int> parseSlots(const std::string& text)
{
  std::set<int> slots;
  std::size_t start = 0;
  while (start <= text.size())
  {
    const std::size_t comma = text.find(',', start);
    const std::string item =
      text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const std::size_t dash = item.find('-');
    const unsigned long long a = parseUnsigned(item.substr(0, dash), "--paired");
    const unsigned long long b =
      dash == std::string::npos ? a : parseUnsigned(item.substr(dash + 1), "--paired");
    if (a < 1 || b > 16 || a > b)
    {
      badOption("--paired: \"" + item + "\" is not a slot or range within 1..16");
    }
    for (unsigned long long s = a; s <= b; ++s)
    {
      slots.insert(static_cast<int>(s));
    }
    if (comma == std::string::npos)
    {
      break;
    }
    start = comma + 1;
  }
  return slots;
}

void setNonBlocking(int fd)
{
  const int flags = ::fcntl(fd, F_GETFL, 0);
  ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
}

/// Listening TCP socket on address:port; throws with the reason.
int listenOn(const std::string& address, int port)
{
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1)
  {
    badOption("--listen wants an IPv4 address, not \"" + address + "\"");
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0)
  {
    throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  }
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 || ::listen(fd, 4) != 0)
  {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error(
      "cannot listen on " + address + ":" + std::to_string(port) + ": " + why);
  }
  setNonBlocking(fd);
  return fd;
}

/// Connects to 127.0.0.1:port (the emulator, on this host: immediate); -1 on failure.
int connectLoopback(int port)
{
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0)
  {
    return -1;
  }
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0)
  {
    ::close(fd);
    return -1;
  }
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  setNonBlocking(fd);
  return fd;
}

/// One relayed port: a listening socket and at most one connection pair
/// (client <-> emulator). A new client replaces the pair, as the emulator
/// itself does; either side closing closes both. Buffers are bounded (a
/// client that reads nothing is disconnected rather than growing memory).
struct Relay
{
  int listenFd = -1;
  int target = 0; ///< the emulator's port
  int client = -1, upstream = -1;
  std::string toClient, toUpstream;

  static constexpr std::size_t MaxBuffer = 16u << 20;

  void closePair()
  {
    if (this->client >= 0)
    {
      ::close(this->client);
    }
    if (this->upstream >= 0)
    {
      ::close(this->upstream);
    }
    this->client = this->upstream = -1;
    this->toClient.clear();
    this->toUpstream.clear();
  }

  void accept()
  {
    const int fd = ::accept(this->listenFd, nullptr, nullptr);
    if (fd < 0)
    {
      return;
    }
    this->closePair();
    const int up = connectLoopback(this->target);
    if (up < 0)
    {
      ::close(fd); // the emulator refuses: so does the relay
      return;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    setNonBlocking(fd);
    this->client = fd;
    this->upstream = up;
  }

  /// Moves bytes from `from` into `buffer`; false when `from` closed or failed.
  static bool pull(int from, std::string& buffer)
  {
    char chunk[65536];
    const ssize_t k = ::recv(from, chunk, sizeof(chunk), 0);
    if (k == 0)
    {
      return false;
    }
    if (k < 0)
    {
      return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
    }
    buffer.append(chunk, static_cast<std::size_t>(k));
    return buffer.size() <= MaxBuffer;
  }

  /// Writes what `to` accepts now; false when it failed.
  static bool push(int to, std::string& buffer)
  {
    while (!buffer.empty())
    {
      const ssize_t k = ::send(to, buffer.data(), buffer.size(), MSG_NOSIGNAL);
      if (k < 0)
      {
        return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
      }
      buffer.erase(0, static_cast<std::size_t>(k));
    }
    return true;
  }
};

} // namespace

int main(int argc, char** argv)
{
  imu::live::TrignoEmulator::Config cfg;
  bool subject = false;
  double duration = 0.0;
  bool watchStdin = false;
  long port = 0;
  std::string listenAddress = "127.0.0.1";
  unsigned long long dropAfter = 0, stallAfter = 0, shortAfter = 0;
  bool drop = false, stall = false, shortFrame = false;
  double stallSeconds = 2.0;
  unsigned long long shortBytes = 7;
  std::string garbagePrefix;

  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string
    {
      if (i + 1 >= argc)
      {
        badOption(arg + " needs a value");
      }
      return argv[++i];
    };
    if (arg == "-h" || arg == "--help")
    {
      std::fputs(Usage, stdout);
      return 0;
    }
    else if (arg == "--paired")
    {
      cfg.paired = parseSlots(value());
    }
    else if (arg == "--rate")
    {
      cfg.rate = parseDouble(value(), arg);
      if (!(cfg.rate > 0.0 && cfg.rate <= 100000.0))
      {
        badOption("--rate must be within (0, 100000] Hz");
      }
    }
    else if (arg == "--port")
    {
      const unsigned long long p = parseUnsigned(value(), arg);
      if (p != 0 && (p < 1 || p > 65533))
      {
        badOption("--port must be 0 or within 1..65533 (the aux port is N+2)");
      }
      port = static_cast<long>(p);
    }
    else if (arg == "--listen")
    {
      listenAddress = value();
    }
    else if (arg == "--sensor-type")
    {
      const std::string t = value();
      if (t.size() != 1 || !((t[0] >= 'A' && t[0] <= 'Z') || (t[0] >= 'a' && t[0] <= 'z')))
      {
        badOption("--sensor-type wants one letter");
      }
      cfg.sensorType = t[0];
    }
    else if (arg == "--big-endian")
    {
      cfg.bigEndian = true;
    }
    else if (arg == "--legacy")
    {
      cfg.legacy = true;
    }
    else if (arg == "--imu")
    {
      cfg.layout = imu::live::TrignoAuxLayout::IMU;
    }
    else if (arg == "--subject")
    {
      subject = true;
    }
    else if (arg == "--duration")
    {
      duration = parseDouble(value(), arg);
      if (duration < 0.0)
      {
        badOption("--duration must not be negative");
      }
    }
    else if (arg == "--watch-stdin")
    {
      watchStdin = true;
    }
    else if (arg == "--drop-after")
    {
      dropAfter = parseUnsigned(value(), arg);
      drop = true;
    }
    else if (arg == "--stall-after")
    {
      stallAfter = parseUnsigned(value(), arg);
      stall = true;
    }
    else if (arg == "--stall-seconds")
    {
      stallSeconds = parseDouble(value(), arg);
      if (!(stallSeconds > 0.0 && stallSeconds <= 3600.0))
      {
        badOption("--stall-seconds must be within (0, 3600]");
      }
    }
    else if (arg == "--short-frame-after")
    {
      shortAfter = parseUnsigned(value(), arg);
      shortFrame = true;
    }
    else if (arg == "--short-bytes")
    {
      shortBytes = parseUnsigned(value(), arg);
      if (shortBytes < 1 || shortBytes >= 12 * 16)
      {
        badOption("--short-bytes must be within 1..191 (a frame has 192 bytes)");
      }
    }
    else if (arg == "--garbage-reply")
    {
      garbagePrefix = value();
      if (garbagePrefix.empty())
      {
        badOption("--garbage-reply needs a non-empty command prefix");
      }
    }
    else
    {
      badOption("unknown option \"" + arg + "\"");
    }
  }
  if (listenAddress != "127.0.0.1" && port == 0)
  {
    badOption("--listen needs --port (the emulator's own ports are on 127.0.0.1)");
  }

  struct sigaction sa
  {
  };
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  try
  {
    if (subject)
    {
      if (cfg.layout != imu::live::TrignoAuxLayout::IMU)
      {
        badOption("--subject needs --imu (the legacy port carries no gyroscope or magnetometer)");
      }
      cfg.imuGenerator = imu::live::TrignoEmulator::virtualSubject(cfg.rate);
    }
    imu::live::TrignoEmulator emulator(cfg);
    if (drop)
    {
      emulator.dropAfterFrames(dropAfter);
    }
    if (stall)
    {
      emulator.stallAfterFrames(stallAfter, stallSeconds);
    }
    if (shortFrame)
    {
      emulator.shortFrameAfter(shortAfter, static_cast<std::size_t>(shortBytes));
    }
    if (!garbagePrefix.empty())
    {
      emulator.garbageReplyTo(garbagePrefix);
    }

    std::vector<Relay> relays;
    int shownCommand = emulator.commandPort(), shownAux = emulator.auxPort(),
        shownEmg = emulator.emgPort();
    if (port != 0)
    {
      const int p = static_cast<int>(port);
      relays.resize(3);
      relays[0].target = emulator.commandPort();
      relays[1].target = emulator.emgPort();
      relays[2].target = emulator.auxPort();
      for (int r = 0; r < 3; ++r)
      {
        relays[static_cast<std::size_t>(r)].listenFd = listenOn(listenAddress, p + r);
      }
      shownCommand = p;
      shownEmg = p + 1;
      shownAux = p + 2;
    }
    std::printf("command %d aux %d emg %d\n", shownCommand, shownAux, shownEmg);
    std::fflush(stdout);

    const double begin = imu::live::hostNow();
    bool stdinOpen = watchStdin;
    while (QuitSignal == 0)
    {
      if (duration > 0.0 && imu::live::hostNow() - begin >= duration)
      {
        break;
      }
      std::vector<pollfd> fds;
      if (stdinOpen)
      {
        fds.push_back({ STDIN_FILENO, POLLIN, 0 });
      }
      const std::size_t relayBase = fds.size();
      for (const auto& r : relays)
      {
        fds.push_back({ r.listenFd, POLLIN, 0 });
        fds.push_back(
          { r.client, static_cast<short>(POLLIN | (r.toClient.empty() ? 0 : POLLOUT)), 0 });
        fds.push_back(
          { r.upstream, static_cast<short>(POLLIN | (r.toUpstream.empty() ? 0 : POLLOUT)), 0 });
      }
      // Bounded wait: signals, the duration and stdin are seen within 100 ms.
      const int n = ::poll(fds.data(), fds.size(), 100);
      if (n < 0 && errno != EINTR)
      {
        throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
      }
      if (n <= 0)
      {
        continue;
      }
      if (stdinOpen && fds[0].revents)
      {
        char buf[4096];
        const ssize_t k =
          ::read(STDIN_FILENO, buf, sizeof(buf)); // input is ignored; EOF ends the run
        if (k == 0 || (k < 0 && errno != EINTR && errno != EAGAIN))
        {
          break;
        }
      }
      for (std::size_t r = 0; r < relays.size(); ++r)
      {
        Relay& relay = relays[r];
        const pollfd& lf = fds[relayBase + 3 * r];
        const pollfd& cf = fds[relayBase + 3 * r + 1];
        const pollfd& uf = fds[relayBase + 3 * r + 2];
        if (relay.client >= 0)
        {
          bool ok = true;
          if (cf.revents & (POLLIN | POLLHUP | POLLERR))
          {
            ok = Relay::pull(relay.client, relay.toUpstream);
          }
          if (ok && (uf.revents & (POLLIN | POLLHUP | POLLERR)))
          {
            ok = Relay::pull(relay.upstream, relay.toClient);
          }
          // Flush what arrived even when a side just closed (the emulator's
          // last frames before a drop reach the client), then close the pair.
          const bool pushed = Relay::push(relay.upstream, relay.toUpstream) &&
            Relay::push(relay.client, relay.toClient);
          if (!ok || !pushed)
          {
            relay.closePair();
          }
        }
        if (lf.revents & POLLIN)
        {
          relay.accept();
        }
      }
    }
    for (auto& r : relays)
    {
      r.closePair();
      ::close(r.listenFd);
    }
    std::fprintf(stderr, "imu_trigno_emulator: %llu frames sent, %d command connection(s)%s\n",
      static_cast<unsigned long long>(emulator.framesSent()), emulator.commandConnections(),
      QuitSignal ? " (stopped by a signal)" : "");
  }
  catch (const std::exception& ex)
  {
    std::fprintf(stderr, "imu_trigno_emulator: %s\n", ex.what());
    return 1;
  }
  return 0;
}
