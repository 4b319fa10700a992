// SPDX-License-Identifier: BSD-3-Clause
// The loopback Trigno server emulator (TrignoEmulator.h), over the same
// protocol definitions as the driver.
#include "TrignoEmulator.h"

#include "imu/base/Constants.h"
#include "imu/base/TrackedPoints.h"
#include "imu/sim/VirtualSubject.h"

#include "imu/live/Socket.h"

#include <algorithm>
#include <memory>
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

std::string trim(const std::string& s)
{
  return trimTrignoReply(s);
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

std::array<float, 9> TrignoEmulator::defaultImuValue(std::uint64_t frame, int sensor)
{
  const auto a = defaultValue(frame, sensor);
  return { { a[0], a[1], a[2], static_cast<float>(sensor) / 4.0f,
    -static_cast<float>(frame % 64) / 8.0f, 1.0f, 20.0f, static_cast<float>(sensor), -40.0f } };
}

TrignoEmulator::ImuGenerator TrignoEmulator::virtualSubject(double rate, int repetitions)
{
  sim::Options so;
  so.task = sim::Task::ShoulderAbduction;
  so.repetitions = repetitions;
  so.samplingRate = rate;
  so.seed = 2017;
  auto r = std::make_shared<const sim::Result>(sim::simulate(so));
  const auto& points = trackedPointNames();
  struct Slot
  {
    const Signal* acc = nullptr;
    const Signal* gyr = nullptr;
    const Signal* mag = nullptr;
  };
  auto slots = std::make_shared<std::array<Slot, TrignoSlots>>();
  for (int n = 0; n < TrignoSlots && n < static_cast<int>(points.size()); ++n)
  {
    (*slots)[static_cast<std::size_t>(n)] = { r->imu.find(points[n] + "_ACCEL"),
      r->imu.find(points[n] + "_GYRO"), r->imu.find(points[n] + "_MAGN") };
  }
  return [r, slots](std::uint64_t frame, int sensor) -> std::array<float, 9>
  {
    std::array<float, 9> v{};
    const Slot& s = (*slots)[static_cast<std::size_t>(sensor - 1)];
    const std::size_t rows = r->imu.rows();
    if (!s.acc || !s.gyr || !s.mag || rows == 0)
    {
      return v;
    }
    const std::size_t k = static_cast<std::size_t>(frame % rows);
    for (int c = 0; c < 3; ++c)
    {
      v[static_cast<std::size_t>(c)] = static_cast<float>(s.acc->at(k, c) / TrignoStandardGravity);
      v[static_cast<std::size_t>(3 + c)] = static_cast<float>(s.gyr->at(k, c) * 180.0 / kPi);
      v[static_cast<std::size_t>(6 + c)] = static_cast<float>(s.mag->at(k, c));
    }
    return v;
  };
}

std::array<float, 3> TrignoEmulator::defaultValue(std::uint64_t frame, int sensor)
{
  return { { static_cast<float>(frame % 4096) / 64.0f, static_cast<float>(sensor) / 16.0f,
    -1.0f } };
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
  if (!this->Cfg.imuGenerator)
  {
    this->Cfg.imuGenerator = &TrignoEmulator::defaultImuValue;
  }
  if (!(this->Cfg.rate > 0.0 && this->Cfg.rate <= 100000.0))
  {
    throw std::invalid_argument("TrignoEmulator: rate must be within (0, 100000] Hz");
  }
  this->CommandListen = listenLoopback(this->CommandPort);
  this->AuxListen = listenLoopback(this->AuxPort);
  this->EmgListen = listenLoopback(this->EmgPort);
  if (this->CommandListen < 0 || this->AuxListen < 0 || this->EmgListen < 0 ||
    !makePipe(this->WakePipe))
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
  o.layout = this->Cfg.layout;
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
  this->ShortBytes = std::min(bytes, trignoAuxFrameBytes(this->Cfg.layout) - 1);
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

  auto closeClient = [](EmuClient& c)
  {
    closeFd(c.fd);
    c.in.clear();
    c.out.clear();
    c.closeAfterFlush = false;
  };
  auto closeAllClients = [&]()
  {
    closeClient(cmd);
    closeClient(aux);
    closeClient(emg);
    this->Streaming = false;
  };
  auto answer = [&](const std::string& command) -> std::string
  {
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
      command.rfind("UPSAMPLE", 0) == 0 || command == "FRAME INTERVAL?" ||
      command == "MAX SAMPLES AUX?";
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
  auto frameBytes = [&](std::uint64_t k)
  {
    std::string f;
    f.reserve(trignoAuxFrameBytes(this->Cfg.layout));
    for (int s = 1; s <= TrignoSlots; ++s)
    {
      const bool paired = this->Cfg.paired.count(s) != 0;
      if (this->Cfg.layout == TrignoAuxLayout::IMU)
      {
        std::array<float, 9> v{};
        if (paired)
        {
          v = this->Cfg.imuGenerator(k, s);
        }
        for (float x : v)
        {
          appendTrignoFloat(x, bigEndian, f);
        }
        continue;
      }
      std::array<float, 3> v{ { 0.0f, 0.0f, 0.0f } };
      if (paired)
      {
        v = this->Cfg.generator(k, s);
      }
      for (float x : v)
      {
        appendTrignoFloat(x, bigEndian, f);
      }
    }
    return f;
  };
  // Sends what is buffered within a bound (used before closing on a fault).
  auto drain = [&](EmuClient& c)
  {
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
            appendTrignoFloat(0.0f, bigEndian, emg.out);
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
        c.out =
          std::string("Delsys Trigno System Digital Protocol Version 3.6.0 ") + TrignoTerminator;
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
          while (c.fd >= 0 && (end = c.in.find(TrignoTerminator)) != std::string::npos)
          {
            const std::string command = trim(c.in.substr(0, end));
            c.in.erase(0, end + 4);
            c.out += answer(command) + TrignoTerminator;
          }
          if (c.in.size() > TrignoMaxReplyBytes)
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
