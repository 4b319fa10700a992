// SPDX-License-Identifier: BSD-3-Clause
// Delsys Trigno TCP driver and loopback emulator (imu/Trigno.h). POSIX
// sockets, written by hand: no packaged library speaks the Trigno SDK
// protocol. Every socket is non-blocking and every wait is a poll() with a
// bound, so neither a stalled server nor a stalled client can hang a caller.
#include "imu/live/trigno/Trigno.h"

#include "imu/base/TrackedPoints.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <locale>
#include <stdexcept>
#include <sstream>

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

namespace
{

const char* const Terminator = TrignoTerminator;
constexpr std::size_t MaxReplyBytes = TrignoMaxReplyBytes;
constexpr std::size_t AuxFrameBytes = TrignoAuxFrameBytes;
constexpr std::size_t EmgFrameBytes = TrignoEmgFrameBytes;

/// Thrown inside the driver when stop() interrupts a wait.
struct Interrupted
{
};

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
int connectTcp(const std::string& host, int port, double timeout, std::string& error, int wakeFd = -1)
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

std::string trim(const std::string& s)
{
  return trimTrignoReply(s);
}

/// The reply as it can be shown to a user: printable ASCII, others as \xNN,
/// at most 80 characters.
std::string printable(const std::string& s)
{
  std::string out;
  for (unsigned char c : s)
  {
    if (out.size() >= 80)
    {
      out += "...";
      break;
    }
    if (c >= 0x20 && c < 0x7F)
    {
      out += static_cast<char>(c);
    }
    else
    {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02X", c);
      out += buf;
    }
  }
  return out;
}

bool isPrintable(const std::string& s)
{
  return std::all_of(s.begin(), s.end(),
    [](char c) { return static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) < 0x7F; });
}

/// Parses a whole string as a finite double (C locale digits only).
bool parseNumber(const std::string& s, double& value)
{
  if (s.empty() || s.size() > 40 ||
    s.find_first_not_of("0123456789.+-eE") != std::string::npos)
  {
    return false;
  }
  std::istringstream in(s);
  in.imbue(std::locale::classic());
  in >> value;
  return !in.fail() && in.eof() && std::isfinite(value);
}

float decodeFloat(const std::uint8_t* p, bool bigEndian)
{
  std::uint32_t u = 0;
  if (bigEndian)
  {
    u = (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
      std::uint32_t(p[3]);
  }
  else
  {
    u = (std::uint32_t(p[3]) << 24) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[1]) << 8) |
      std::uint32_t(p[0]);
  }
  float f;
  std::memcpy(&f, &u, sizeof(f));
  return f;
}

void encodeFloat(float f, bool bigEndian, std::string& out)
{
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof(u));
  char b[4];
  for (int i = 0; i < 4; ++i)
  {
    const int shift = bigEndian ? 8 * (3 - i) : 8 * i;
    b[i] = static_cast<char>((u >> shift) & 0xFF);
  }
  out.append(b, 4);
}

std::string formatSeconds(double s)
{
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", s);
  return buf;
}

} // namespace

// ---------------------------------------------------------------------------
// Mapping

std::vector<std::pair<int, std::string>> parseTrignoMapping(const std::string& mapping)
{
  std::vector<std::pair<int, std::string>> out;
  std::string entry;
  auto flush = [&out](const std::string& raw) {
    const std::string e = trim(raw);
    if (e.empty())
    {
      return;
    }
    const auto eq = e.find('=');
    if (eq == std::string::npos)
    {
      throw DriverError("Delsys Trigno: mapping entry '" + printable(e) + "' is not id=point");
    }
    std::string key = trim(e.substr(0, eq));
    const std::string point = trim(e.substr(eq + 1));
    if (key.rfind("trigno", 0) == 0)
    {
      key = key.substr(6);
    }
    int slot = 0;
    const bool digits =
      !key.empty() && key.size() <= 2 && key.find_first_not_of("0123456789") == std::string::npos;
    if (digits)
    {
      slot = std::atoi(key.c_str());
    }
    if (!digits || slot < 1 || slot > TrignoSlots)
    {
      throw DriverError("Delsys Trigno: mapping entry '" + printable(e) +
        "' does not name a sensor (trigno1..trigno16 or 1..16)");
    }
    if (point.empty() || !isPrintable(point) || point.find_first_of(" \t,;=") != std::string::npos)
    {
      throw DriverError("Delsys Trigno: mapping entry '" + printable(e) + "' has no valid point name");
    }
    for (const auto& p : out)
    {
      if (p.first == slot)
      {
        throw DriverError("Delsys Trigno: mapping names sensor " + std::to_string(slot) + " twice");
      }
    }
    out.emplace_back(slot, point);
  };
  for (char c : mapping)
  {
    if (c == ',' || c == ';' || c == '\n')
    {
      flush(entry);
      entry.clear();
    }
    else
    {
      entry += c;
    }
  }
  flush(entry);
  return out;
}

// ---------------------------------------------------------------------------
// The protocol without sockets

std::string trimTrignoReply(const std::string& s)
{
  const char* ws = " \t\r\n";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string::npos)
  {
    return std::string();
  }
  return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

bool takeTrignoReply(std::string& buffer, std::string& reply, const std::string& what, const std::string& where)
{
  const std::size_t terminator = std::strlen(Terminator);
  const auto end = buffer.find(Terminator);
  // A terminator starting within the first MaxReplyBytes + 1 bytes ends an
  // acceptable reply; without one there, no acceptable reply can follow.
  const bool tooLong = end == std::string::npos ? buffer.size() >= MaxReplyBytes + terminator
                                                : end > MaxReplyBytes;
  if (tooLong)
  {
    throw DriverError("Delsys Trigno at " + where + ": the answer to " + what + " exceeds " +
      std::to_string(MaxReplyBytes) + " bytes without a terminator");
  }
  if (end == std::string::npos)
  {
    return false;
  }
  reply = buffer.substr(0, end);
  buffer.erase(0, end + terminator);
  return true;
}

TrignoSetup negotiateTrigno(const std::string& greeting, const std::vector<int>& slots,
  const std::function<std::string(const std::string&)>& ask,
  const std::function<void(const TrignoSetup&)>& beforeStart, const std::string& where)
{
  if (greeting.rfind(TrignoGreetingPrefix, 0) != 0)
  {
    throw DriverError("Delsys Trigno at " + where + ": unexpected greeting '" + printable(greeting) +
      "' (is this a Trigno Control Utility?)");
  }
  auto bad = [&](const std::string& command, const std::string& reply, const std::string& expected) {
    return DriverError("Delsys Trigno at " + where + ": " + command + " answered '" + printable(reply) +
      "' (expected " + expected + ")");
  };
  auto yesNo = [&](const std::string& command) {
    const std::string r = ask(command);
    if (r == "YES")
    {
      return true;
    }
    if (r == "NO")
    {
      return false;
    }
    throw bad(command, r, "YES or NO");
  };

  TrignoSetup setup;
  if (slots.empty())
  {
    for (int n = 1; n <= TrignoSlots; ++n)
    {
      if (yesNo("SENSOR " + std::to_string(n) + " PAIRED?"))
      {
        setup.slots.push_back(n);
      }
    }
    if (setup.slots.empty())
    {
      throw DriverError("Delsys Trigno at " + where + ": no sensor is paired");
    }
  }
  else
  {
    setup.slots = slots;
    for (int n : slots)
    {
      if (!yesNo("SENSOR " + std::to_string(n) + " PAIRED?"))
      {
        throw DriverError("Delsys Trigno at " + where + ": sensor " + std::to_string(n) + " is not paired");
      }
    }
  }
  for (int n : setup.slots)
  {
    const std::string command = "SENSOR " + std::to_string(n) + " TYPE?";
    const std::string r = ask(command);
    if (r.empty() || r.size() > 8 || r.find_first_not_of(
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789") != std::string::npos)
    {
      throw bad(command, r, "a sensor type letter");
    }
    setup.types.push_back(r);
  }
  // Pin the byte order and the legacy layout of the auxiliary port.
  {
    const std::string r = ask("ENDIAN LITTLE");
    if (r.find("OK") == std::string::npos)
    {
      throw bad("ENDIAN LITTLE", r, "OK");
    }
  }
  for (const char* command : { "BACKWARDS COMPATIBILITY ON", "UPSAMPLE OFF" })
  {
    const std::string r = ask(command);
    if (r.find("INVALID") != std::string::npos)
    {
      setup.notes.push_back(std::string("the server does not know '") + command + "' (a legacy server)");
    }
    else if (r.find("OK") == std::string::npos)
    {
      throw bad(command, r, "OK");
    }
  }
  // The legacy frame: 13.5 ms holding 2 auxiliary samples (148.148 Hz),
  // assumed when the server does not know the queries (older versions).
  double interval = 0.0135, perFrame = 2;
  {
    const std::string r = ask("FRAME INTERVAL?");
    if (r.find("INVALID") != std::string::npos)
    {
      setup.notes.push_back("the server does not know 'FRAME INTERVAL?': the legacy 13.5 ms frame is assumed");
    }
    else if (!parseNumber(r, interval) || !(interval > 0.0) || interval > 10.0)
    {
      throw bad("FRAME INTERVAL?", r, "a frame interval in seconds");
    }
  }
  {
    const std::string r = ask("MAX SAMPLES AUX?");
    if (r.find("INVALID") != std::string::npos)
    {
      setup.notes.push_back("the server does not know 'MAX SAMPLES AUX?': the legacy 2 samples per frame are assumed");
    }
    else if (!parseNumber(r, perFrame) || perFrame < 1 || perFrame > 1000 || perFrame != std::floor(perFrame))
    {
      throw bad("MAX SAMPLES AUX?", r, "a number of samples per frame");
    }
  }
  setup.rate = perFrame / interval;
  if (!(setup.rate >= 1.0 && setup.rate <= 10000.0))
  {
    throw DriverError("Delsys Trigno at " + where + ": auxiliary rate " + std::to_string(setup.rate) +
      " Hz (MAX SAMPLES AUX / FRAME INTERVAL) is outside 1..10000 Hz");
  }
  if (beforeStart)
  {
    beforeStart(setup);
  }
  {
    const std::string r = ask("START");
    if (r.find("OK") == std::string::npos)
    {
      throw bad("START", r, "OK; is another program the master of the server?");
    }
  }
  return setup;
}

std::vector<DeviceInfo> trignoDevices(const TrignoSetup& setup, const std::string& mapping)
{
  const std::vector<std::pair<int, std::string>> entries = parseTrignoMapping(mapping);
  std::vector<DeviceInfo> devices;
  const auto& thesis = trackedPointNames();
  for (std::size_t i = 0; i < setup.slots.size(); ++i)
  {
    DeviceInfo d;
    d.id = "trigno" + std::to_string(setup.slots[i]);
    d.product = "Trigno sensor type " + (i < setup.types.size() ? setup.types[i] : std::string("?"));
    d.point = i < thesis.size() ? thesis[i] : d.id;
    for (const auto& m : entries)
    {
      if (m.first == setup.slots[i])
      {
        d.point = m.second;
      }
    }
    devices.push_back(d);
  }
  return devices;
}

TrignoAuxDecoder::TrignoAuxDecoder(std::vector<int> slots, double rate)
  : Slots(std::move(slots))
  , Rate(rate)
{
  for (int n : this->Slots)
  {
    if (n < 1 || n > TrignoSlots)
    {
      throw std::invalid_argument("TrignoAuxDecoder: slot " + std::to_string(n) + " is outside 1..16");
    }
  }
  if (!(rate > 0.0) || !std::isfinite(rate))
  {
    throw std::invalid_argument("TrignoAuxDecoder: the rate must be positive and finite");
  }
  this->Pending.reserve(AuxFrameBytes);
}

TrignoAuxDecoder::Counts TrignoAuxDecoder::feed(const std::uint8_t* data, std::size_t n, double now,
  const std::function<void(const Sample&)>& onSample)
{
  Counts counts;
  std::size_t pos = 0;
  while (pos < n)
  {
    // Complete the pending frame, or decode whole frames in place.
    const std::uint8_t* frame = nullptr;
    if (!this->Pending.empty() || n - pos < AuxFrameBytes)
    {
      const std::size_t take = std::min(AuxFrameBytes - this->Pending.size(), n - pos);
      this->Pending.insert(this->Pending.end(), data + pos, data + pos + take);
      pos += take;
      if (this->Pending.size() < AuxFrameBytes)
      {
        break;
      }
      frame = this->Pending.data();
    }
    else
    {
      frame = data + pos;
      pos += AuxFrameBytes;
    }
    if (this->Rejoined)
    {
      // Frames the elapsed time accounts for were lost while away: skip
      // their numbers so they are missing cells, not invented.
      this->Rejoined = false;
      const double expected = (now - this->LastFrameHostTime) * this->Rate;
      const double skip = std::floor(expected + 0.5) - 1.0;
      if (skip > 0 && skip < 1e12)
      {
        const auto s = static_cast<std::uint64_t>(skip);
        this->NextFrame += s;
        counts.counterGaps += s * this->Slots.size();
      }
    }
    const std::uint64_t number = this->NextFrame++;
    this->LastFrameHostTime = now;
    ++counts.frames;
    // Copy the frame first: onSample may throw, and Pending is reused.
    std::array<std::uint8_t, AuxFrameBytes> bytes;
    std::memcpy(bytes.data(), frame, AuxFrameBytes);
    this->Pending.clear();
    for (std::size_t d = 0; d < this->Slots.size(); ++d)
    {
      const std::uint8_t* v = bytes.data() + 12 * static_cast<std::size_t>(this->Slots[d] - 1);
      Sample s;
      s.device = static_cast<int>(d);
      s.hostTime = now;
      s.hasCounter = true;
      s.counter = static_cast<std::uint32_t>(number % TrignoFrameCounterModulo);
      s.counterModulo = TrignoFrameCounterModulo;
      s.hasAcc = true;
      bool ok = true;
      for (int j = 0; j < 3; ++j)
      {
        const double g = decodeFloat(v + 4 * j, false);
        ok = ok && std::isfinite(g) && std::fabs(g) <= TrignoMaxAccG;
        s.acc[static_cast<std::size_t>(j)] = g * TrignoStandardGravity;
      }
      if (!ok)
      {
        ++counts.packetErrors;
        continue;
      }
      if (onSample)
      {
        onSample(s);
      }
      ++counts.samples;
    }
  }
  return counts;
}

std::size_t TrignoAuxDecoder::dropPartial()
{
  const std::size_t n = this->Pending.size();
  this->Pending.clear();
  return n;
}

void TrignoAuxDecoder::rejoined()
{
  this->Rejoined = this->LastFrameHostTime >= 0.0;
}

// ---------------------------------------------------------------------------
// TrignoDriver

struct TrignoDriver::Connection
{
  int cmd = -1, aux = -1, emg = -1;
  std::string cmdBuffer;            ///< received command-port bytes not yet a reply
  std::size_t emgPending = 0;       ///< bytes of a partial EMG frame
};

TrignoDriver::TrignoDriver(TrignoOptions options)
  : Options(std::move(options))
{
}

TrignoDriver::~TrignoDriver()
{
  this->stop();
}

std::string TrignoDriver::endpoint(int port) const
{
  const bool v6 = this->Options.host.find(':') != std::string::npos;
  return (v6 ? "[" + this->Options.host + "]" : this->Options.host) + ":" + std::to_string(port);
}

bool TrignoDriver::running() const
{
  return this->Running.load();
}

std::vector<DeviceInfo> TrignoDriver::devices() const
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  return this->Devices;
}

std::vector<int> TrignoDriver::sensorSlots() const
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  return this->Slots;
}

std::string TrignoDriver::greeting() const
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  return this->Greeting;
}

double TrignoDriver::rate() const
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  return this->Rate;
}

DriverStats TrignoDriver::stats() const
{
  DriverStats s;
  s.samples = this->Samples.load();
  s.packetErrors = this->PacketErrors.load();
  s.counterGaps = this->CounterGaps.load();
  s.timeouts = this->Timeouts.load();
  s.deviceLosses = this->DeviceLosses.load();
  return s;
}

void TrignoDriver::emit(Event::Kind kind, const std::string& message)
{
  if (!this->TheSink)
  {
    return;
  }
  Event e;
  e.kind = kind;
  e.device = -1;
  e.hostTime = hostNow();
  e.message = message;
  this->TheSink->onEvent(e);
}

void TrignoDriver::closeAll(Connection& c)
{
  closeFd(c.cmd);
  closeFd(c.aux);
  closeFd(c.emg);
  c.cmdBuffer.clear();
  c.emgPending = 0;
  if (this->Aux)
  {
    this->Aux->dropPartial();
  }
}

bool TrignoDriver::sleepInterruptible(double seconds)
{
  const double deadline = hostNow() + seconds;
  while (!this->StopRequested.load())
  {
    const double left = deadline - hostNow();
    if (left <= 0)
    {
      return true;
    }
    pollfd p{ this->WakePipe[0], POLLIN, 0 };
    ::poll(&p, 1, pollMs(left));
  }
  return false;
}

namespace
{
/// Reads one reply (up to the terminator) from the command socket within
/// timeout; wakeFd >= 0 makes the wait interruptible (throws Interrupted).
std::string readReply(int fd, std::string& buffer, double timeout, int wakeFd,
  const std::string& what, const std::string& where)
{
  const double deadline = hostNow() + timeout;
  for (;;)
  {
    std::string reply;
    if (takeTrignoReply(buffer, reply, what, where))
    {
      return reply;
    }
    const double left = deadline - hostNow();
    if (left <= 0)
    {
      throw DriverError("Delsys Trigno at " + where + ": no answer to " + what + " within " +
        formatSeconds(timeout) + " s");
    }
    pollfd p[2] = { { fd, POLLIN, 0 }, { wakeFd, POLLIN, 0 } };
    const int r = ::poll(p, wakeFd >= 0 ? 2 : 1, pollMs(left));
    if (r < 0 && errno != EINTR)
    {
      throw DriverError("Delsys Trigno at " + where + ": " + std::strerror(errno));
    }
    if (wakeFd >= 0 && (p[1].revents & POLLIN))
    {
      throw Interrupted();
    }
    if (r > 0 && p[0].revents)
    {
      char chunk[4096];
      const ssize_t n = ::recv(fd, chunk, sizeof(chunk), 0);
      if (n == 0)
      {
        throw DriverError("Delsys Trigno at " + where + ": the server closed the connection (waiting for the answer to " + what + ")");
      }
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)
      {
        throw DriverError("Delsys Trigno at " + where + ": " + std::strerror(errno) + " (waiting for the answer to " + what + ")");
      }
      if (n > 0)
      {
        buffer.append(chunk, static_cast<std::size_t>(n));
      }
    }
  }
}
} // namespace

void TrignoDriver::handshake(Connection& c, bool first)
{
  const TrignoOptions& o = this->Options;
  const std::string where = this->endpoint(o.commandPort);
  const int wake = first ? -1 : this->WakePipe[0];
  std::string error;
  this->closeAll(c);
  c.cmd = connectTcp(o.host, o.commandPort, o.connectTimeout, error, wake);
  if (c.cmd < 0)
  {
    throw DriverError("Delsys Trigno: cannot connect to the command port " + where + ": " + error);
  }
  const std::string greeting = trim(readReply(c.cmd, c.cmdBuffer, o.replyTimeout, wake, "the connection (greeting)", where));
  auto ask = [&](const std::string& command) {
    if (!sendAll(c.cmd, command + Terminator, o.replyTimeout))
    {
      throw DriverError("Delsys Trigno at " + where + ": cannot send " + command);
    }
    return trim(readReply(c.cmd, c.cmdBuffer, o.replyTimeout, wake, command, where));
  };
  std::vector<int> slots;
  if (first)
  {
    slots = o.sensors; // empty: every paired slot
  }
  else
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    slots = this->Slots;
  }
  // Between the queries and START: the rate must not have changed across a
  // reconnection, and the data ports are connected.
  auto connectData = [&](const TrignoSetup& setup) {
    if (!first)
    {
      const double before = this->rate();
      if (std::fabs(setup.rate - before) > 1e-6 * before)
      {
        throw DriverError("Delsys Trigno at " + where + ": the auxiliary rate changed from " +
          std::to_string(before) + " to " + std::to_string(setup.rate) + " Hz");
      }
    }
    c.aux = connectTcp(o.host, o.auxPort, o.connectTimeout, error, wake);
    if (c.aux < 0)
    {
      throw DriverError("Delsys Trigno: cannot connect to the auxiliary data port " + this->endpoint(o.auxPort) + ": " + error);
    }
    if (o.emgPort > 0)
    {
      c.emg = connectTcp(o.host, o.emgPort, o.connectTimeout, error, wake);
      if (c.emg < 0)
      {
        throw DriverError("Delsys Trigno: cannot connect to the EMG data port " + this->endpoint(o.emgPort) + ": " + error);
      }
    }
  };
  const TrignoSetup setup = negotiateTrigno(greeting, slots, ask, connectData, where);
  if (first)
  {
    std::vector<DeviceInfo> devices = trignoDevices(setup, o.mapping);
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Slots = setup.slots;
    this->Devices = devices;
    this->Rate = setup.rate;
  }
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Greeting = greeting;
  }
  for (const auto& n : setup.notes)
  {
    this->emit(Event::Kind::Info, "Delsys Trigno at " + where + ": " + n);
  }
}

void TrignoDriver::start(Sink& sink)
{
  std::lock_guard<std::mutex> guard(this->StartStop);
  if (this->Worker.joinable() || this->Running.load())
  {
    throw DriverError("Delsys Trigno: already streaming (stop() first)");
  }
  const TrignoOptions& o = this->Options;
  auto validPort = [](int p) { return p >= 1 && p <= 65535; };
  if (!validPort(o.commandPort) || !validPort(o.auxPort) || (o.emgPort != 0 && !validPort(o.emgPort)))
  {
    throw DriverError("Delsys Trigno: a port is outside 1..65535 (command " + std::to_string(o.commandPort) +
      ", aux " + std::to_string(o.auxPort) + ", EMG " + std::to_string(o.emgPort) + ")");
  }
  for (std::size_t i = 0; i < o.sensors.size(); ++i)
  {
    if (o.sensors[i] < 1 || o.sensors[i] > TrignoSlots)
    {
      throw DriverError("Delsys Trigno: sensor " + std::to_string(o.sensors[i]) + " is outside 1..16");
    }
    if (std::find(o.sensors.begin(), o.sensors.begin() + static_cast<std::ptrdiff_t>(i), o.sensors[i]) !=
      o.sensors.begin() + static_cast<std::ptrdiff_t>(i))
    {
      throw DriverError("Delsys Trigno: sensor " + std::to_string(o.sensors[i]) + " is listed twice");
    }
  }
  for (double t : { o.connectTimeout, o.replyTimeout, o.stallTimeout, o.reconnectInterval })
  {
    if (!(t > 0.0 && t <= 600.0))
    {
      throw DriverError("Delsys Trigno: timeouts and intervals must be within (0, 600] s");
    }
  }
  parseTrignoMapping(o.mapping); // malformed mapping: error before any connection

  if (!makePipe(this->WakePipe))
  {
    throw DriverError(std::string("Delsys Trigno: pipe: ") + std::strerror(errno));
  }
  this->StopRequested = false;
  this->Samples = 0;
  this->PacketErrors = 0;
  this->CounterGaps = 0;
  this->Timeouts = 0;
  this->DeviceLosses = 0;
  this->Reconnections = 0;
  this->Aux.reset();
  this->TheSink = &sink; // the first handshake may report Info (legacy server); errors are thrown
  this->Conn.reset(new Connection());
  try
  {
    this->handshake(*this->Conn, true);
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Aux.reset(new TrignoAuxDecoder(this->Slots, this->Rate));
  }
  catch (...)
  {
    this->closeAll(*this->Conn);
    this->Conn.reset();
    closeFd(this->WakePipe[0]);
    closeFd(this->WakePipe[1]);
    this->TheSink = nullptr;
    throw;
  }
  this->Running = true;
  this->Worker = std::thread([this] { this->worker(); });
}

void TrignoDriver::stop()
{
  std::lock_guard<std::mutex> guard(this->StartStop);
  if (!this->Worker.joinable() && !this->Conn)
  {
    return;
  }
  this->StopRequested = true;
  if (this->WakePipe[1] >= 0)
  {
    const char b = 1;
    (void)!::write(this->WakePipe[1], &b, 1);
  }
  if (this->Worker.joinable())
  {
    this->Worker.join();
  }
  if (this->Conn && this->Conn->cmd >= 0)
  {
    // Tell the server; bounded waits, failures ignored (it may be gone).
    const double t = std::min(this->Options.replyTimeout, 1.0);
    Connection& c = *this->Conn;
    try
    {
      if (sendAll(c.cmd, std::string("STOP") + Terminator, t))
      {
        readReply(c.cmd, c.cmdBuffer, t, -1, "STOP", this->endpoint(this->Options.commandPort));
      }
      sendAll(c.cmd, std::string("QUIT") + Terminator, t);
    }
    catch (const DriverError&)
    {
    }
  }
  if (this->Conn)
  {
    this->closeAll(*this->Conn);
    this->Conn.reset();
  }
  closeFd(this->WakePipe[0]);
  closeFd(this->WakePipe[1]);
  this->Running = false;
}

void TrignoDriver::worker()
{
  Connection& c = *this->Conn;
  try
  {
    while (!this->StopRequested.load())
    {
      if (!this->streamUntilLost(c))
      {
        break;
      }
      this->closeAll(c);
      ++this->DeviceLosses;
      this->emit(Event::Kind::DeviceLost, "Delsys Trigno at " + this->endpoint(this->Options.commandPort) +
        ": connection lost; reconnecting every " + formatSeconds(this->Options.reconnectInterval) + " s");
      std::string lastError;
      while (!this->StopRequested.load())
      {
        if (!this->sleepInterruptible(this->Options.reconnectInterval))
        {
          break;
        }
        try
        {
          this->handshake(c, false);
          ++this->Reconnections;
          this->emit(Event::Kind::DeviceRejoined,
            "Delsys Trigno at " + this->endpoint(this->Options.commandPort) + ": streaming again");
          break;
        }
        catch (const DriverError& e)
        {
          this->closeAll(c);
          if (lastError != e.what())
          {
            lastError = e.what();
            this->emit(Event::Kind::Info, std::string("reconnection failed: ") + e.what());
          }
        }
      }
    }
  }
  catch (const Interrupted&)
  {
  }
  catch (const std::exception& e)
  {
    // A sink that throws ends the stream; report it once (best effort).
    this->Running = false;
    try
    {
      this->emit(Event::Kind::Error, std::string("Delsys Trigno: stream ended: ") + e.what());
    }
    catch (...)
    {
    }
  }
  catch (...)
  {
    this->Running = false;
  }
}

bool TrignoDriver::streamUntilLost(Connection& c)
{
  const TrignoOptions& o = this->Options;
  const std::string where = this->endpoint(o.auxPort);
  TrignoAuxDecoder& aux = *this->Aux;
  aux.rejoined(); // no effect before the first frame
  double lastByte = hostNow();
  bool stalled = false;
  std::uint64_t reportedErrors = this->PacketErrors.load();
  double lastErrorReport = -1e9;
  std::vector<std::uint8_t> chunk(64 * 1024);
  bool cmdGone = false, emgGone = false;
  double goneAt = 0.0;
  // Grace for the aux bytes still in flight when the other ports ended.
  const double goneGrace = std::min(0.2, o.stallTimeout);

  auto reportErrors = [&](double now, bool force) {
    const std::uint64_t total = this->PacketErrors.load();
    if (total != reportedErrors && (force || now - lastErrorReport >= 1.0))
    {
      this->emit(Event::Kind::PacketError, "Delsys Trigno at " + where + ": " +
          std::to_string(total - reportedErrors) + " malformed sample(s) skipped (" +
          std::to_string(total) + " in the session)");
      reportedErrors = total;
      lastErrorReport = now;
    }
  };

  // The connection is lost: a partial frame left is a truncated frame.
  auto lost = [&](double now) {
    const std::size_t partial = aux.dropPartial();
    if (partial > 0)
    {
      ++this->PacketErrors;
      this->emit(Event::Kind::PacketError, "Delsys Trigno at " + where + ": truncated frame (" +
          std::to_string(partial) + " of " + std::to_string(AuxFrameBytes) +
          " bytes) at the end of the connection");
      reportedErrors = this->PacketErrors.load();
    }
    reportErrors(now, true);
    return true;
  };

  while (!this->StopRequested.load())
  {
    pollfd p[4];
    int n = 0;
    p[n++] = { this->WakePipe[0], POLLIN, 0 };
    const int iAux = n;
    p[n++] = { c.aux, POLLIN, 0 };
    const int iCmd = n;
    p[n++] = { cmdGone ? -1 : c.cmd, POLLIN, 0 };
    int iEmg = -1;
    if (c.emg >= 0)
    {
      iEmg = n;
      p[n++] = { emgGone ? -1 : c.emg, POLLIN, 0 };
    }
    const double now0 = hostNow();
    const double wait = (cmdGone || emgGone) ? std::max(0.0, goneAt + goneGrace - now0)
      : stalled                              ? o.stallTimeout
                                             : std::max(0.0, lastByte + o.stallTimeout - now0);
    const int r = ::poll(p, static_cast<nfds_t>(n), pollMs(std::min(wait, 1.0)));
    if (r < 0 && errno != EINTR)
    {
      return lost(hostNow());
    }
    if (p[0].revents & POLLIN)
    {
      return false;
    }
    if (p[iCmd].revents && !cmdGone)
    {
      // The command port only matters here for its end (server gone);
      // unsolicited text is discarded. The aux bytes already received are
      // still read (below) before the loss is declared.
      char discard[1024];
      const ssize_t k = ::recv(c.cmd, discard, sizeof(discard), 0);
      cmdGone = k == 0 || (k < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR);
      if (cmdGone && !emgGone)
      {
        goneAt = hostNow();
      }
    }
    if (iEmg >= 0 && p[iEmg].revents && !emgGone)
    {
      const ssize_t k = ::recv(c.emg, chunk.data(), chunk.size(), 0);
      emgGone = k == 0 || (k < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR);
      if (emgGone && !cmdGone)
      {
        goneAt = hostNow();
      }
      if (k > 0)
      {
        c.emgPending = (c.emgPending + static_cast<std::size_t>(k)) % EmgFrameBytes;
      }
    }
    const double now = hostNow();
    if (p[iAux].revents)
    {
      const ssize_t k = ::recv(c.aux, chunk.data(), chunk.size(), 0);
      if (k == 0 || (k < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR))
      {
        return lost(now);
      }
      if (k > 0)
      {
        lastByte = now;
        if (stalled)
        {
          stalled = false;
          this->emit(Event::Kind::Info, "Delsys Trigno at " + where + ": data again after a stall");
        }
        // Counted per sample, as they are delivered (stats() is read meanwhile).
        const TrignoAuxDecoder::Counts counts =
          aux.feed(chunk.data(), static_cast<std::size_t>(k), now, [this](const Sample& s) {
            this->TheSink->onSample(s);
            ++this->Samples;
          });
        this->PacketErrors += counts.packetErrors;
        this->CounterGaps += counts.counterGaps;
        reportErrors(now, false);
      }
    }
    else if ((cmdGone || emgGone) && now - goneAt >= goneGrace)
    {
      return lost(now); // the server went away and no aux byte is left to read
    }
    else if (!stalled && now - lastByte >= o.stallTimeout)
    {
      stalled = true;
      ++this->Timeouts;
      this->emit(Event::Kind::Timeout, "Delsys Trigno at " + where + ": no data for " +
          formatSeconds(o.stallTimeout) + " s");
    }
  }
  return false;
}

// ---------------------------------------------------------------------------
// TrignoEmulator

namespace
{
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

struct EmuClient
{
  int fd = -1;
  std::string in, out;
  bool closeAfterFlush = false;
};

/// Writes what the socket takes now; false when the peer is gone.
bool flushSome(EmuClient& c)
{
  while (!c.out.empty())
  {
    const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL);
    if (n > 0)
    {
      c.out.erase(0, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR)
    {
      continue;
    }
    return n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK);
  }
  return true;
}
} // namespace

std::array<float, 3> TrignoEmulator::defaultValue(std::uint64_t frame, int sensor)
{
  return { { static_cast<float>(frame % 4096) / 64.0f, static_cast<float>(sensor) / 16.0f, -1.0f } };
}

TrignoEmulator::TrignoEmulator()
  : TrignoEmulator(Config())
{
}

TrignoEmulator::TrignoEmulator(Config config)
  : Cfg(std::move(config))
{
  if (!this->Cfg.generator)
  {
    this->Cfg.generator = &TrignoEmulator::defaultValue;
  }
  if (!(this->Cfg.rate > 0.0 && this->Cfg.rate <= 100000.0))
  {
    throw std::invalid_argument("TrignoEmulator: rate must be within (0, 100000] Hz");
  }
  this->CommandListen = listenLoopback(this->CommandPort);
  this->AuxListen = listenLoopback(this->AuxPort);
  this->EmgListen = listenLoopback(this->EmgPort);
  if (this->CommandListen < 0 || this->AuxListen < 0 || this->EmgListen < 0 || !makePipe(this->WakePipe))
  {
    const std::string why = std::strerror(errno);
    closeFd(this->CommandListen);
    closeFd(this->AuxListen);
    closeFd(this->EmgListen);
    throw std::runtime_error("TrignoEmulator: cannot listen on 127.0.0.1: " + why);
  }
  this->Thread = std::thread([this] { this->serve(); });
}

TrignoEmulator::~TrignoEmulator()
{
  this->Quit = true;
  this->wake();
  if (this->Thread.joinable())
  {
    this->Thread.join();
  }
  closeFd(this->CommandListen);
  closeFd(this->AuxListen);
  closeFd(this->EmgListen);
  closeFd(this->WakePipe[0]);
  closeFd(this->WakePipe[1]);
}

void TrignoEmulator::wake()
{
  if (this->WakePipe[1] >= 0)
  {
    const char b = 1;
    (void)!::write(this->WakePipe[1], &b, 1);
  }
}

TrignoOptions TrignoEmulator::options() const
{
  TrignoOptions o;
  o.host = "127.0.0.1";
  o.commandPort = this->CommandPort;
  o.auxPort = this->AuxPort;
  return o;
}

void TrignoEmulator::dropAfterFrames(std::uint64_t n)
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  this->DropAfter = n;
}

void TrignoEmulator::stallAfterFrames(std::uint64_t n, double seconds)
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  this->StallAfter = n;
  this->StallSeconds = seconds;
}

void TrignoEmulator::shortFrameAfter(std::uint64_t n, std::size_t bytes)
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  this->ShortAfter = n;
  this->ShortBytes = std::min(bytes, AuxFrameBytes - 1);
}

void TrignoEmulator::garbageReplyTo(const std::string& prefix)
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  this->GarbagePrefix = prefix;
}

void TrignoEmulator::refuseConnections()
{
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Refuse = true;
  }
  this->wake();
  // Wait (bounded) until the serving thread has closed the listeners.
  for (int i = 0; i < 200; ++i)
  {
    {
      std::lock_guard<std::mutex> lock(this->Mutex);
      if (this->CommandListen < 0)
      {
        return;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::vector<std::string> TrignoEmulator::commands() const
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  return this->Commands;
}

void TrignoEmulator::serve()
{
  EmuClient cmd, aux, emg;
  bool bigEndian = this->Cfg.bigEndian;
  bool started = false;     // a START was ever received (the frame clock runs)
  double origin = 0.0;      // host time of frame 0 (frame k due at origin + k / rate)
  double stallUntil = -1.0; // > now: stalled
  const double rate = this->Cfg.rate;

  auto closeClient = [](EmuClient& c) {
    closeFd(c.fd);
    c.in.clear();
    c.out.clear();
    c.closeAfterFlush = false;
  };
  auto closeAllClients = [&]() {
    closeClient(cmd);
    closeClient(aux);
    closeClient(emg);
    this->Streaming = false;
  };
  auto answer = [&](const std::string& command) -> std::string {
    {
      std::lock_guard<std::mutex> lock(this->Mutex);
      this->Commands.push_back(command);
      if (!this->GarbagePrefix.empty() && command.rfind(this->GarbagePrefix, 0) == 0)
      {
        this->GarbagePrefix.clear();
        return std::string("\x01\xFE%#GARBAGE\x7F\xFF", 12);
      }
    }
    if (command == "START")
    {
      const double now = hostNow();
      const std::uint64_t sent = this->FramesSent.load();
      if (!started)
      {
        started = true;
        origin = now - static_cast<double>(sent) / rate;
      }
      else
      {
        // Frames due while nobody streamed are lost, as a station's would be.
        const double due = std::floor((now - origin) * rate);
        if (due > static_cast<double>(sent))
        {
          this->FramesSent = static_cast<std::uint64_t>(due);
        }
      }
      this->Streaming = true;
      return "OK";
    }
    if (command == "STOP")
    {
      this->Streaming = false;
      return "OK";
    }
    if (command == "QUIT")
    {
      cmd.closeAfterFlush = true;
      return "BYE";
    }
    if (command == "ENDIAN LITTLE" || command == "ENDIAN BIG")
    {
      bigEndian = command == "ENDIAN BIG";
      return "OK";
    }
    if (command == "ENDIANNESS?")
    {
      return bigEndian ? "BIG" : "LITTLE";
    }
    const bool newer = command.rfind("BACKWARDS COMPATIBILITY", 0) == 0 ||
      command.rfind("UPSAMPLE", 0) == 0 || command == "FRAME INTERVAL?" || command == "MAX SAMPLES AUX?";
    if (newer && this->Cfg.legacy)
    {
      return "INVALID COMMAND";
    }
    if (command == "BACKWARDS COMPATIBILITY ON" || command == "BACKWARDS COMPATIBILITY OFF" ||
      command == "UPSAMPLE ON" || command == "UPSAMPLE OFF")
    {
      return "OK";
    }
    if (command == "FRAME INTERVAL?")
    {
      char buf[40];
      std::snprintf(buf, sizeof(buf), "%.17g", 2.0 / rate);
      return buf;
    }
    if (command == "MAX SAMPLES AUX?")
    {
      return "2";
    }
    if (command == "MASTER?")
    {
      return "YES";
    }
    if (command == "MASTER")
    {
      return "NEW MASTER";
    }
    int n = 0;
    char what[16] = { 0 };
    char tail = 0;
    if (std::sscanf(command.c_str(), "SENSOR %d %15[A-Z]%c", &n, what, &tail) == 3 && tail == '?' &&
      n >= 1 && n <= TrignoSlots)
    {
      const bool paired = this->Cfg.paired.count(n) != 0;
      if (std::strcmp(what, "PAIRED") == 0)
      {
        return paired ? "YES" : "NO";
      }
      if (std::strcmp(what, "TYPE") == 0)
      {
        return paired ? std::string(1, this->Cfg.sensorType) : std::string("INVALID SENSOR");
      }
    }
    return "INVALID COMMAND";
  };
  auto frameBytes = [&](std::uint64_t k) {
    std::string f;
    f.reserve(AuxFrameBytes);
    for (int s = 1; s <= TrignoSlots; ++s)
    {
      std::array<float, 3> v{ { 0.0f, 0.0f, 0.0f } };
      if (this->Cfg.paired.count(s))
      {
        v = this->Cfg.generator(k, s);
      }
      for (float x : v)
      {
        encodeFloat(x, bigEndian, f);
      }
    }
    return f;
  };
  // Sends what is buffered within a bound (used before closing on a fault).
  auto drain = [&](EmuClient& c) {
    const double deadline = hostNow() + 2.0;
    while (c.fd >= 0 && !c.out.empty() && hostNow() < deadline)
    {
      if (!flushSome(c))
      {
        break;
      }
      if (!c.out.empty())
      {
        pollfd p{ c.fd, POLLOUT, 0 };
        ::poll(&p, 1, 10);
      }
    }
  };

  while (!this->Quit.load())
  {
    {
      std::lock_guard<std::mutex> lock(this->Mutex);
      if (this->Refuse && this->CommandListen >= 0)
      {
        closeFd(this->CommandListen);
        closeFd(this->AuxListen);
        closeFd(this->EmgListen);
      }
    }
    // Frames due now.
    const double now = hostNow();
    double nextDue = now + 0.05;
    const bool stalled = stallUntil > now;
    if (stallUntil > 0 && !stalled)
    {
      stallUntil = -1.0;
    }
    if (this->Streaming.load() && aux.fd >= 0 && !stalled)
    {
      const double due = std::floor((now - origin) * rate) + 1.0; // frames with time <= now
      while (static_cast<double>(this->FramesSent.load()) < due && aux.out.size() < (4u << 20))
      {
        const std::uint64_t k = this->FramesSent.load();
        aux.out += frameBytes(k);
        if (emg.fd >= 0)
        {
          for (int s = 0; s < TrignoEmgFloats; ++s)
          {
            encodeFloat(0.0f, bigEndian, emg.out);
          }
        }
        this->FramesSent = k + 1;
        std::uint64_t dropAfter, stallAfter, shortAfter;
        std::size_t shortBytes;
        double stallSeconds;
        {
          std::lock_guard<std::mutex> lock(this->Mutex);
          dropAfter = this->DropAfter;
          stallAfter = this->StallAfter;
          stallSeconds = this->StallSeconds;
          shortAfter = this->ShortAfter;
          shortBytes = this->ShortBytes;
        }
        if (k == shortAfter)
        {
          aux.out += frameBytes(k + 1).substr(0, shortBytes);
          this->FramesSent = k + 2;
          {
            std::lock_guard<std::mutex> lock(this->Mutex);
            this->ShortAfter = UINT64_MAX;
          }
          drain(aux);
          closeAllClients();
          break;
        }
        if (k == dropAfter)
        {
          {
            std::lock_guard<std::mutex> lock(this->Mutex);
            this->DropAfter = UINT64_MAX;
          }
          drain(aux);
          closeAllClients();
          break;
        }
        if (k == stallAfter)
        {
          {
            std::lock_guard<std::mutex> lock(this->Mutex);
            this->StallAfter = UINT64_MAX;
          }
          stallUntil = now + stallSeconds;
          origin += stallSeconds; // the frame clock pauses
          break;
        }
      }
      nextDue = origin + (static_cast<double>(this->FramesSent.load())) / rate;
    }
    if (stallUntil > now)
    {
      nextDue = std::min(nextDue, stallUntil);
    }

    pollfd p[7];
    int n = 0;
    p[n++] = { this->WakePipe[0], POLLIN, 0 };
    int listeners[3] = { -1, -1, -1 };
    {
      std::lock_guard<std::mutex> lock(this->Mutex);
      listeners[0] = this->CommandListen;
      listeners[1] = this->AuxListen;
      listeners[2] = this->EmgListen;
    }
    const int iListen = n;
    for (int fd : listeners)
    {
      p[n++] = { fd, POLLIN, 0 };
    }
    EmuClient* clients[3] = { &cmd, &aux, &emg };
    const int iClients = n;
    for (EmuClient* c : clients)
    {
      p[n++] = { c->fd, static_cast<short>(POLLIN | (c->out.empty() ? 0 : POLLOUT)), 0 };
    }
    ::poll(p, static_cast<nfds_t>(n), pollMs(std::max(0.0, nextDue - hostNow())));
    if (p[0].revents & POLLIN)
    {
      char buf[64];
      while (::read(this->WakePipe[0], buf, sizeof(buf)) > 0)
      {
      }
    }
    for (int i = 0; i < 3; ++i)
    {
      if (listeners[i] < 0 || !(p[iListen + i].revents & POLLIN))
      {
        continue;
      }
      const int fd = ::accept(listeners[i], nullptr, nullptr);
      if (fd < 0)
      {
        continue;
      }
      setNonBlocking(fd);
      int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
      EmuClient& c = *clients[i];
      closeClient(c); // a new connection replaces the old one
      c.fd = fd;
      if (i == 0)
      {
        ++this->CommandConnections;
        c.out = std::string("Delsys Trigno System Digital Protocol Version 3.6.0 ") + Terminator;
      }
    }
    for (int i = 0; i < 3; ++i)
    {
      EmuClient& c = *clients[i];
      const short ev = p[iClients + i].revents;
      if (c.fd < 0 || p[iClients + i].fd != c.fd || ev == 0)
      {
        continue;
      }
      if (ev & (POLLIN | POLLHUP | POLLERR))
      {
        char buf[4096];
        const ssize_t k = ::recv(c.fd, buf, sizeof(buf), 0);
        if (k == 0 || (k < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR))
        {
          if (i == 0)
          {
            this->Streaming = false;
          }
          closeClient(c);
          continue;
        }
        if (k > 0 && i == 0)
        {
          c.in.append(buf, static_cast<std::size_t>(k));
          std::size_t end;
          while (c.fd >= 0 && (end = c.in.find(Terminator)) != std::string::npos)
          {
            const std::string command = trim(c.in.substr(0, end));
            c.in.erase(0, end + 4);
            c.out += answer(command) + Terminator;
          }
          if (c.in.size() > MaxReplyBytes)
          {
            closeClient(c);
            continue;
          }
        }
      }
      if (!flushSome(c))
      {
        closeClient(c);
        continue;
      }
      if (c.closeAfterFlush && c.out.empty())
      {
        closeClient(c);
      }
    }
    // Flush the data clients even when poll did not report them.
    for (EmuClient* c : { &aux, &emg })
    {
      if (c->fd >= 0 && !c->out.empty() && !flushSome(*c))
      {
        closeClient(*c);
      }
    }
  }
  closeAllClients();
}

} // namespace live
} // namespace imu
