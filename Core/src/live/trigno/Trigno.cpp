// SPDX-License-Identifier: BSD-3-Clause
// Delsys Trigno TCP driver (imu/live/trigno/Trigno.h). POSIX
// sockets, written by hand: no packaged library speaks the Trigno SDK
// protocol. Every socket is non-blocking and every wait is a poll() with a
// bound, so neither a stalled server nor a stalled client can hang a caller.
#include "imu/live/trigno/Trigno.h"

#include "imu/live/Socket.h"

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

using namespace net;

namespace
{

std::string formatSeconds(double s)
{
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", s);
  return buf;
}

} // namespace

// ---------------------------------------------------------------------------
// TrignoDriver

struct TrignoDriver::Connection
{
  int cmd = -1, aux = -1, emg = -1;
  std::string cmdBuffer;      ///< received command-port bytes not yet a reply
  std::size_t emgPending = 0; ///< bytes of a partial EMG frame
};

TrignoDriver::TrignoDriver(TrignoOptions options)
  : Options(std::move(options))
{
  if (this->Options.auxPort == 0)
  {
    this->Options.auxPort = trignoDefaultAuxPort(this->Options.layout);
  }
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
        throw DriverError("Delsys Trigno at " + where +
          ": the server closed the connection (waiting for the answer to " + what + ")");
      }
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)
      {
        throw DriverError("Delsys Trigno at " + where + ": " + std::strerror(errno) +
          " (waiting for the answer to " + what + ")");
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
  const std::string greeting = trimTrignoReply(
    readReply(c.cmd, c.cmdBuffer, o.replyTimeout, wake, "the connection (greeting)", where));
  auto ask = [&](const std::string& command)
  {
    if (!sendAll(c.cmd, command + TrignoTerminator, o.replyTimeout))
    {
      throw DriverError("Delsys Trigno at " + where + ": cannot send " + command);
    }
    return trimTrignoReply(readReply(c.cmd, c.cmdBuffer, o.replyTimeout, wake, command, where));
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
  auto connectData = [&](const TrignoSetup& setup)
  {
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
      throw DriverError("Delsys Trigno: cannot connect to the auxiliary data port " +
        this->endpoint(o.auxPort) + ": " + error);
    }
    if (o.emgPort > 0)
    {
      c.emg = connectTcp(o.host, o.emgPort, o.connectTimeout, error, wake);
      if (c.emg < 0)
      {
        throw DriverError("Delsys Trigno: cannot connect to the EMG data port " +
          this->endpoint(o.emgPort) + ": " + error);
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
  if (!validPort(o.commandPort) || !validPort(o.auxPort) ||
    (o.emgPort != 0 && !validPort(o.emgPort)))
  {
    throw DriverError("Delsys Trigno: a port is outside 1..65535 (command " +
      std::to_string(o.commandPort) + ", aux " + std::to_string(o.auxPort) + ", EMG " +
      std::to_string(o.emgPort) + ")");
  }
  for (std::size_t i = 0; i < o.sensors.size(); ++i)
  {
    if (o.sensors[i] < 1 || o.sensors[i] > TrignoSlots)
    {
      throw DriverError(
        "Delsys Trigno: sensor " + std::to_string(o.sensors[i]) + " is outside 1..16");
    }
    if (std::find(o.sensors.begin(), o.sensors.begin() + static_cast<std::ptrdiff_t>(i),
          o.sensors[i]) != o.sensors.begin() + static_cast<std::ptrdiff_t>(i))
    {
      throw DriverError(
        "Delsys Trigno: sensor " + std::to_string(o.sensors[i]) + " is listed twice");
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
    this->Aux.reset(new TrignoAuxDecoder(this->Slots, this->Rate, this->Options.layout));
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
      if (sendAll(c.cmd, std::string("STOP") + TrignoTerminator, t))
      {
        readReply(c.cmd, c.cmdBuffer, t, -1, "STOP", this->endpoint(this->Options.commandPort));
      }
      sendAll(c.cmd, std::string("QUIT") + TrignoTerminator, t);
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
      this->emit(Event::Kind::DeviceLost,
        "Delsys Trigno at " + this->endpoint(this->Options.commandPort) +
          ": connection lost; reconnecting every " +
          formatSeconds(this->Options.reconnectInterval) + " s");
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

  auto reportErrors = [&](double now, bool force)
  {
    const std::uint64_t total = this->PacketErrors.load();
    if (total != reportedErrors && (force || now - lastErrorReport >= 1.0))
    {
      this->emit(Event::Kind::PacketError,
        "Delsys Trigno at " + where + ": " + std::to_string(total - reportedErrors) +
          " malformed sample(s) skipped (" + std::to_string(total) + " in the session)");
      reportedErrors = total;
      lastErrorReport = now;
    }
  };

  // The connection is lost: a partial frame left is a truncated frame.
  auto lost = [&](double now)
  {
    const std::size_t partial = aux.dropPartial();
    if (partial > 0)
    {
      ++this->PacketErrors;
      this->emit(Event::Kind::PacketError,
        "Delsys Trigno at " + where + ": truncated frame (" + std::to_string(partial) + " of " +
          std::to_string(trignoAuxFrameBytes(aux.layout())) +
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
        c.emgPending = (c.emgPending + static_cast<std::size_t>(k)) % TrignoEmgFrameBytes;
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
          aux.feed(chunk.data(), static_cast<std::size_t>(k), now,
            [this](const Sample& s)
            {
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
      this->emit(Event::Kind::Timeout,
        "Delsys Trigno at " + where + ": no data for " + formatSeconds(o.stallTimeout) + " s");
    }
  }
  return false;
}

} // namespace live
} // namespace imu
