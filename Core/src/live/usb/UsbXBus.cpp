// SPDX-License-Identifier: BSD-3-Clause
// imu::live::UsbXBusDriver (imu/live/usb/UsbXBus.h): Xsens MTi devices over native USB
// with libusb-1.0. The XBus handshake and the streaming state machine are
// written by hand from the public protocol facts (no packaged library drives
// MTi devices over libusb); bytes are decoded by the shared xbus::Parser.
//
// Threads: start() runs the handshake on the caller's thread, then one worker
// thread owns every libusb object until stop() joins it. Transfer callbacks
// run inside libusb_handle_events_timeout_completed() on that worker (or
// inside a synchronous handshake transfer on the same thread), so the device
// state needs no lock; only the counters read by stats() and the device list
// are guarded by a mutex.
#include "imu/live/usb/UsbXBus.h"

#include "imu/base/TrackedPoints.h"

#include <libusb.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

namespace imu
{
namespace live
{

std::vector<std::pair<std::uint16_t, std::uint16_t>> defaultXsensUsbIds()
{
  return { { 0x2639, 0x0001 }, { 0x2639, 0x0002 }, { 0x2639, 0x0003 }, { 0x2639, 0x0011 },
    { 0x2639, 0x0012 }, { 0x2639, 0x0013 }, { 0x2639, 0x0014 } };
}

namespace
{

std::string hex16(std::uint16_t v)
{
  char buf[8];
  std::snprintf(buf, sizeof(buf), "%04x", static_cast<unsigned>(v));
  return buf;
}

std::string upper(std::string s)
{
  for (auto& c : s)
  {
    c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  return s;
}

bool matches(const std::vector<std::pair<std::uint16_t, std::uint16_t>>& ids, std::uint16_t vendor,
  std::uint16_t product)
{
  for (const auto& id : ids)
  {
    if (id.first == vendor && id.second == product)
    {
      return true;
    }
  }
  return false;
}

std::string formatSeconds(double s)
{
  std::ostringstream os;
  os << s << " s";
  return os.str();
}

} // namespace

struct UsbXBusDriver::Impl
{
  struct Device;

  struct Transfer
  {
    libusb_transfer* usb = nullptr;
    Device* device = nullptr;
    Impl* impl = nullptr;
    bool inFlight = false;
    std::vector<unsigned char> buffer;
  };

  enum class State
  {
    Closed,    ///< not connected (before start or after release)
    Handshake, ///< configuring: frames go to the reply queue
    Streaming, ///< measurement: MTData2 frames become samples
    Losing     ///< lost, waiting for the in-flight transfers to return
  };

  struct Device
  {
    int index = 0;
    DeviceInfo info;
    int bus = 0, address = 0;
    libusb_device_handle* handle = nullptr;
    int interfaceNumber = -1;
    unsigned char epIn = 0, epOut = 0;
    State state = State::Closed;
    std::unique_ptr<xbus::Parser> parser;
    std::vector<xbus::Frame> replies;
    std::vector<std::unique_ptr<Transfer>> transfers;
    int inFlight = 0;
    // Streaming bookkeeping (worker thread only).
    double lastData = 0.0;
    bool timedOut = false;
    bool hasLastCounter = false;
    std::uint16_t lastCounter = 0;
    double lastErrorReport = 0.0;
    std::uint64_t reportedErrors = 0;
    xbus::ParserStats previousParsers; ///< parser counts of earlier connections
    UsbXBusDeviceStats work;           ///< counters updated on the worker thread
    bool lost = false; ///< lost during the session and not back (not: closed by stop)
    /// Raw bytes go to Sink::onRawBytes from the GoToMeasurement reply on
    /// (the chunk holding the ack may hold the first samples too).
    bool forwardRaw = false;
  };

  UsbXBusOptions Options;
  Sink* SinkPtr = nullptr;
  libusb_context* Context = nullptr;
  std::vector<std::unique_ptr<Device>> Devices;
  std::thread Worker;
  std::atomic<bool> StopRequested{ false };
  std::atomic<bool> Running{ false };
  std::set<std::pair<int, int>> Foreign; ///< bus/address of matching devices not in the session
  /// bus/address of devices whose return failed, reported once (until they
  /// rejoin or leave the bus): a device that hangs mid-handshake is retried
  /// at every hot-plug poll without a warning each time.
  std::set<std::pair<int, int>> FailedReturns;
  double NextPoll = 0.0;

  mutable std::mutex StatsMutex;
  std::vector<UsbXBusDeviceStats> Snapshot;
  std::vector<DeviceInfo> Infos;

  void emit(Event::Kind kind, int device, const std::string& message)
  {
    Event e;
    e.kind = kind;
    e.device = device;
    e.hostTime = hostNow();
    e.message = message;
    if (this->SinkPtr)
    {
      this->SinkPtr->onEvent(e);
    }
  }

  std::string label(const Device& d) const
  {
    std::ostringstream os;
    os << "USB XBus device";
    if (!d.info.id.empty())
    {
      os << " " << d.info.id;
    }
    os << " (bus " << d.bus << " address " << d.address << ")";
    return os.str();
  }

  xbus::ParserStats parserTotals(const Device& d) const
  {
    xbus::ParserStats s = d.previousParsers;
    if (d.parser)
    {
      s += d.parser->stats();
    }
    return s;
  }

  void publish(const Device& d)
  {
    UsbXBusDeviceStats s = d.work;
    s.parser = this->parserTotals(d);
    s.lost = d.lost;
    std::lock_guard<std::mutex> lock(this->StatsMutex);
    if (d.index < static_cast<int>(this->Snapshot.size()))
    {
      this->Snapshot[d.index] = s;
    }
  }

  // ---- frames -------------------------------------------------------------

  void onFrame(Device& d, const xbus::Frame& frame, double arrival)
  {
    if (d.state == State::Handshake)
    {
      if (frame.mid == xbus::mid::MTData2)
      {
        return; // leftover measurement data from before GoToConfig
      }
      d.replies.push_back(frame);
      if (frame.mid == xbus::mid::GoToMeasurementAck)
      {
        // Samples may follow in the same transfer: from here on they stream.
        d.state = State::Streaming;
        d.hasLastCounter = false;
        d.lastData = arrival;
      }
      return;
    }
    if (d.state != State::Streaming)
    {
      return;
    }
    if (frame.mid == xbus::mid::MTData2)
    {
      xbus::MTData2 m;
      if (!xbus::decodeMTData2(frame.payload, m, d.parser->stats()))
      {
        return; // counted as malformedData by the decoder
      }
      const Sample s = sampleFromMTData2(m, d.index, arrival);
      if (m.hasPacketCounter)
      {
        if (d.hasLastCounter)
        {
          const std::uint16_t step = static_cast<std::uint16_t>(m.packetCounter - d.lastCounter);
          if (step > 1)
          {
            d.work.counterGaps += step - 1u;
          }
        }
        d.hasLastCounter = true;
        d.lastCounter = m.packetCounter;
      }
      ++d.work.samples;
      if (this->SinkPtr)
      {
        this->SinkPtr->onSample(s);
      }
    }
    else if (frame.mid == xbus::mid::Error)
    {
      ++d.work.deviceErrors;
    }
    else
    {
      ++d.work.otherMessages;
      ++d.parser->stats().unknownMid;
    }
  }

  void newParser(Device& d)
  {
    if (d.parser)
    {
      const auto p = this->parserTotals(d);
      d.previousParsers = p;
    }
    Device* dp = &d;
    d.parser.reset(new xbus::Parser(
      [this, dp](const xbus::Frame& f) { this->onFrame(*dp, f, this->CurrentArrival); }));
  }
  double CurrentArrival = 0.0;

  void feed(Device& d, const unsigned char* data, std::size_t n, double arrival)
  {
    if (n == 0)
    {
      return;
    }
    if (this->SinkPtr && d.forwardRaw && d.index >= 0 &&
      (d.state == State::Streaming || d.state == State::Handshake))
    {
      this->SinkPtr->onRawBytes(d.index, data, n);
    }
    this->CurrentArrival = arrival;
    d.parser->feed(data, n);
  }

  // ---- synchronous handshake ----------------------------------------------

  void send(Device& d, std::uint8_t mid, const std::vector<std::uint8_t>& payload)
  {
    xbus::Frame f;
    f.mid = mid;
    f.payload = payload;
    std::vector<std::uint8_t> bytes = xbus::encode(f);
    int sent = 0;
    const unsigned timeoutMs =
      static_cast<unsigned>(std::max(1.0, this->Options.commandTimeout * 1000));
    const int r = libusb_bulk_transfer(
      d.handle, d.epOut, bytes.data(), static_cast<int>(bytes.size()), &sent, timeoutMs);
    if (r != 0 || sent != static_cast<int>(bytes.size()))
    {
      throw DriverError(this->label(d) + ": sending " + xbus::midName(mid) + " failed (" +
        (r != 0 ? std::string(libusb_error_name(r)) : "short write") + ")");
    }
  }

  /// Sends a command and waits for the reply MID; returns its payload.
  std::vector<std::uint8_t> command(
    Device& d, std::uint8_t mid, const std::vector<std::uint8_t>& payload, std::uint8_t replyMid)
  {
    d.replies.clear();
    this->send(d, mid, payload);
    const double deadline = hostNow() + this->Options.commandTimeout;
    std::vector<unsigned char> buf(
      static_cast<std::size_t>(std::max(64, this->Options.transferSize)));
    while (true)
    {
      for (std::size_t i = 0; i < d.replies.size(); ++i)
      {
        const xbus::Frame& f = d.replies[i];
        if (f.mid == replyMid)
        {
          std::vector<std::uint8_t> out = f.payload;
          d.replies.clear();
          return out;
        }
        if (f.mid == xbus::mid::Error)
        {
          const int code = f.payload.empty() ? -1 : f.payload[0];
          throw DriverError(this->label(d) + " refused " + xbus::midName(mid) +
            " (XBus error code " + std::to_string(code) + ")");
        }
      }
      d.replies.clear();
      const double left = deadline - hostNow();
      if (left <= 0)
      {
        throw DriverError(this->label(d) + " did not answer " + xbus::midName(mid) + " within " +
          formatSeconds(this->Options.commandTimeout));
      }
      if (this->StopRequested)
      {
        throw DriverError(
          this->label(d) + ": stopped while waiting for the reply to " + xbus::midName(mid));
      }
      int got = 0;
      // Read in slices of at most 100 ms so that stop() is never kept waiting
      // by a handshake (a rejoin runs on the worker thread).
      const unsigned ms =
        static_cast<unsigned>(std::max(1.0, std::ceil(std::min(left, 0.1) * 1000)));
      const int r =
        libusb_bulk_transfer(d.handle, d.epIn, buf.data(), static_cast<int>(buf.size()), &got, ms);
      if (got > 0)
      {
        this->feed(d, buf.data(), static_cast<std::size_t>(got), hostNow());
        if (d.state == State::Streaming)
        {
          // GoToMeasurementAck seen inside this read: the reply is queued.
          continue;
        }
      }
      if (r != 0 && r != LIBUSB_ERROR_TIMEOUT && r != LIBUSB_ERROR_OVERFLOW)
      {
        throw DriverError(this->label(d) + ": reading the reply to " + xbus::midName(mid) +
          " failed (" + libusb_error_name(r) + ")");
      }
    }
  }

  /// Opens the device, finds its bulk endpoints and claims the interface.
  void open(Device& d, libusb_device* dev)
  {
    d.bus = libusb_get_bus_number(dev);
    d.address = libusb_get_device_address(dev);
    libusb_config_descriptor* config = nullptr;
    int r = libusb_get_config_descriptor(dev, 0, &config);
    if (r != 0 || !config)
    {
      throw DriverError(this->label(d) + ": cannot read its configuration descriptor (" +
        libusb_error_name(r) + ")");
    }
    d.interfaceNumber = -1;
    for (int i = 0; i < config->bNumInterfaces && d.interfaceNumber < 0; ++i)
    {
      const libusb_interface& itf = config->interface[i];
      for (int a = 0; a < itf.num_altsetting && d.interfaceNumber < 0; ++a)
      {
        const libusb_interface_descriptor& alt = itf.altsetting[a];
        unsigned char in = 0, out = 0;
        for (int e = 0; e < alt.bNumEndpoints; ++e)
        {
          const libusb_endpoint_descriptor& ep = alt.endpoint[e];
          if ((ep.bmAttributes & LIBUSB_TRANSFER_TYPE_MASK) != LIBUSB_TRANSFER_TYPE_BULK)
          {
            continue;
          }
          if ((ep.bEndpointAddress & LIBUSB_ENDPOINT_DIR_MASK) == LIBUSB_ENDPOINT_IN)
          {
            in = in ? in : ep.bEndpointAddress;
          }
          else
          {
            out = out ? out : ep.bEndpointAddress;
          }
        }
        if (in && out)
        {
          d.interfaceNumber = alt.bInterfaceNumber;
          d.epIn = in;
          d.epOut = out;
        }
      }
    }
    libusb_free_config_descriptor(config);
    if (d.interfaceNumber < 0)
    {
      throw DriverError(this->label(d) + " has no interface with bulk IN and OUT endpoints");
    }
    r = libusb_open(dev, &d.handle);
    if (r != 0)
    {
      d.handle = nullptr;
      throw DriverError(this->label(d) + ": cannot open it (" + libusb_error_name(r) +
        (r == LIBUSB_ERROR_ACCESS ? "; check the udev rules / permissions of /dev/bus/usb" : "") +
        ")");
    }
    r = libusb_claim_interface(d.handle, d.interfaceNumber);
    if (r != 0)
    {
      libusb_close(d.handle);
      d.handle = nullptr;
      throw DriverError(this->label(d) + ": cannot claim interface " +
        std::to_string(d.interfaceNumber) + " (" + libusb_error_name(r) + ")");
    }
    this->newParser(d);
    d.state = State::Handshake;
    d.forwardRaw = false;
  }

  /// GoToConfig and ReqDID; returns the device id as 8 (or 16) hex digits.
  std::string identify(Device& d)
  {
    this->command(d, xbus::mid::GoToConfig, {}, xbus::mid::GoToConfigAck);
    const auto id = this->command(d, xbus::mid::ReqDID, {}, xbus::mid::DeviceID);
    if (id.size() != 4 && id.size() != 8)
    {
      throw DriverError(this->label(d) + " sent a DeviceID of " + std::to_string(id.size()) +
        " bytes (expected 4 or 8)");
    }
    std::string s;
    char buf[4];
    for (auto b : id)
    {
      std::snprintf(buf, sizeof(buf), "%02X", static_cast<unsigned>(b));
      s += buf;
    }
    return s;
  }

  /// ReqProductCode and SetOutputConfiguration (checks the echo).
  void configure(Device& d)
  {
    const auto code = this->command(d, xbus::mid::ReqProductCode, {}, xbus::mid::ProductCode);
    std::string product;
    for (auto c : code)
    {
      if (c == 0)
      {
        break;
      }
      product += std::isprint(c) ? static_cast<char>(c) : '?';
    }
    while (!product.empty() && product.back() == ' ')
    {
      product.pop_back();
    }
    if (d.info.product.empty())
    {
      d.info.product = product;
    }
    const auto wanted = UsbXBusDriver::outputConfiguration(this->Options);
    const auto echo = this->command(d, xbus::mid::SetOutputConfiguration,
      xbus::encodeOutputConfiguration(wanted), xbus::mid::OutputConfigurationAck);
    std::vector<std::pair<std::uint16_t, std::uint16_t>> applied;
    if (!xbus::decodeOutputConfiguration(echo, applied) || applied != wanted)
    {
      std::ostringstream os;
      os << this->label(d) << " applied a different output configuration than requested:";
      for (const auto& a : applied)
      {
        os << " " << hex16(a.first) << "@" << a.second;
      }
      os << " (asked:";
      for (const auto& a : wanted)
      {
        os << " " << hex16(a.first) << "@" << a.second;
      }
      os << ")";
      throw DriverError(os.str());
    }
  }

  void goToMeasurement(Device& d)
  {
    d.forwardRaw = true;
    this->command(d, xbus::mid::GoToMeasurement, {}, xbus::mid::GoToMeasurementAck);
    d.state = State::Streaming;
    d.lastData = hostNow();
    d.timedOut = false;
  }

  // ---- asynchronous streaming ---------------------------------------------

  static void LIBUSB_CALL callback(libusb_transfer* t)
  {
    auto* tr = static_cast<Transfer*>(t->user_data);
    tr->impl->completed(*tr);
  }

  void completed(Transfer& tr)
  {
    Device& d = *tr.device;
    tr.inFlight = false;
    --d.inFlight;
    libusb_transfer* t = tr.usb;
    const double arrival = hostNow();
    switch (t->status)
    {
      case LIBUSB_TRANSFER_COMPLETED:
      case LIBUSB_TRANSFER_TIMED_OUT:
        if (t->actual_length > 0)
        {
          d.work.bytes += static_cast<std::uint64_t>(t->actual_length);
          d.lastData = arrival;
          if (d.timedOut)
          {
            d.timedOut = false;
            this->emit(Event::Kind::Info, d.index, this->label(d) + " streams again");
          }
          this->feed(d, t->buffer, static_cast<std::size_t>(t->actual_length), arrival);
        }
        if (d.state == State::Streaming && !this->StopRequested)
        {
          this->submit(tr);
        }
        break;
      case LIBUSB_TRANSFER_CANCELLED:
        break;
      case LIBUSB_TRANSFER_NO_DEVICE:
        this->lose(d, "was unplugged");
        break;
      case LIBUSB_TRANSFER_STALL:
        this->lose(d, "stalled its bulk IN endpoint");
        break;
      case LIBUSB_TRANSFER_OVERFLOW:
        this->lose(d, "overflowed a transfer");
        break;
      case LIBUSB_TRANSFER_ERROR:
      default:
        this->lose(d, "failed a transfer (I/O error)");
        break;
    }
    this->publish(d);
  }

  void submit(Transfer& tr)
  {
    Device& d = *tr.device;
    libusb_fill_bulk_transfer(tr.usb, d.handle, d.epIn, tr.buffer.data(),
      static_cast<int>(tr.buffer.size()), &Impl::callback, &tr, 0);
    const int r = libusb_submit_transfer(tr.usb);
    if (r == 0)
    {
      tr.inFlight = true;
      ++d.inFlight;
    }
    else
    {
      this->lose(d, std::string("refused a transfer (") + libusb_error_name(r) + ")");
    }
  }

  void startTransfers(Device& d)
  {
    const int n = std::max(1, this->Options.transfersPerDevice);
    const std::size_t size = static_cast<std::size_t>(std::max(64, this->Options.transferSize));
    while (static_cast<int>(d.transfers.size()) < n)
    {
      auto tr = std::make_unique<Transfer>();
      tr->usb = libusb_alloc_transfer(0);
      if (!tr->usb)
      {
        throw DriverError(this->label(d) + ": out of memory for USB transfers");
      }
      tr->device = &d;
      tr->impl = this;
      tr->buffer.assign(size, 0);
      d.transfers.push_back(std::move(tr));
    }
    for (auto& tr : d.transfers)
    {
      if (d.state == State::Streaming && !tr->inFlight)
      {
        this->submit(*tr);
      }
    }
  }

  void lose(Device& d, const std::string& why)
  {
    if (d.state != State::Streaming && d.state != State::Handshake)
    {
      return;
    }
    d.state = State::Losing;
    for (auto& tr : d.transfers)
    {
      if (tr->inFlight)
      {
        libusb_cancel_transfer(tr->usb);
      }
    }
    if (!this->StopRequested)
    {
      d.lost = true;
      ++d.work.losses;
      this->emit(Event::Kind::DeviceLost, d.index, this->label(d) + " " + why);
    }
  }

  /// Releases the interface and closes the handle once no transfer is in flight.
  void release(Device& d)
  {
    if (d.inFlight > 0)
    {
      return; // transfers still owned by libusb: never free them
    }
    for (auto& tr : d.transfers)
    {
      libusb_free_transfer(tr->usb);
    }
    d.transfers.clear();
    if (d.handle)
    {
      libusb_release_interface(d.handle, d.interfaceNumber);
      libusb_close(d.handle);
      d.handle = nullptr;
    }
    d.state = State::Closed;
  }

  // ---- worker -------------------------------------------------------------

  void checkDevice(Device& d, double now)
  {
    if (d.state == State::Losing && d.inFlight == 0)
    {
      this->release(d);
      this->publish(d);
    }
    if (d.state != State::Streaming)
    {
      return;
    }
    if (!d.timedOut && now - d.lastData > this->Options.stallTimeout)
    {
      d.timedOut = true;
      ++d.work.timeouts;
      this->emit(Event::Kind::Timeout, d.index,
        this->label(d) + " sent nothing for " + formatSeconds(this->Options.stallTimeout));
      this->publish(d);
    }
    const auto p = this->parserTotals(d);
    const std::uint64_t errors = p.errors() + d.work.deviceErrors;
    if (errors > d.reportedErrors && now - d.lastErrorReport >= this->Options.errorReportInterval)
    {
      std::ostringstream os;
      os << this->label(d) << ": " << (errors - d.reportedErrors)
         << " bad packets skipped (totals: checksum " << p.badChecksum << ", length " << p.badLength
         << ", truncated " << p.truncated << ", unknown message " << p.unknownMid
         << ", unknown data id " << p.unknownDataId << ", malformed data " << p.malformedData
         << ", device errors " << d.work.deviceErrors << ")";
      d.reportedErrors = errors;
      d.lastErrorReport = now;
      this->emit(Event::Kind::PacketError, d.index, os.str());
    }
  }

  bool anyLost() const
  {
    for (const auto& d : this->Devices)
    {
      if (d->state == State::Closed)
      {
        return true;
      }
    }
    return false;
  }

  /// Looks for lost devices on the bus and brings them back.
  void pollRejoin()
  {
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(this->Context, &list);
    if (n < 0)
    {
      return;
    }
    std::set<std::pair<int, int>> present;
    ssize_t i = 0;
    for (; i < n && this->anyLost() && !this->StopRequested; ++i)
    {
      libusb_device* dev = list[i];
      libusb_device_descriptor desc;
      if (libusb_get_device_descriptor(dev, &desc) != 0 ||
        !matches(this->Options.usbIds, desc.idVendor, desc.idProduct))
      {
        continue;
      }
      const std::pair<int, int> where(libusb_get_bus_number(dev), libusb_get_device_address(dev));
      present.insert(where);
      bool inUse = this->Foreign.count(where) > 0;
      for (const auto& d : this->Devices)
      {
        inUse = inUse ||
          (d->state != State::Closed && d->bus == where.first && d->address == where.second);
      }
      if (inUse)
      {
        continue;
      }
      // Identify it on a scratch record; adopt it if its id is a lost device's.
      Device probe;
      probe.index = -1;
      Device* target = nullptr;
      bool opened = false;
      try
      {
        this->open(probe, dev);
        opened = true;
        const std::string id = this->identify(probe);
        for (auto& d : this->Devices)
        {
          if (d->state == State::Closed && d->info.id == id)
          {
            target = d.get();
          }
        }
        if (!target)
        {
          this->Foreign.insert(where);
          this->closeProbe(probe);
          continue;
        }
        this->adopt(*target, probe);
        this->configure(*target);
        // Announced before its first sample (which may come with the ack).
        ++target->work.rejoins;
        target->lost = false;
        this->FailedReturns.erase(where);
        this->emit(Event::Kind::DeviceRejoined, target->index, this->label(*target) + " is back");
        try
        {
          this->goToMeasurement(*target);
          this->startTransfers(*target);
        }
        catch (const DriverError& e)
        {
          this->lose(*target, std::string("failed to restart: ") + e.what());
        }
        this->publish(*target);
      }
      catch (const DriverError& e)
      {
        // Not ready yet, gone again, or hung mid-handshake: release and retry
        // at the next poll. A handshake that failed is said once per device
        // and address; a device that could not even be opened is not (on a
        // re-plug the bus lists a device a moment before its node can be
        // opened, and stale entries of an address just left fail the same way).
        if (opened && this->FailedReturns.insert(where).second && !this->StopRequested)
        {
          const std::string what = e.what();
          const bool unanswered = what.find("did not answer") != std::string::npos;
          std::ostringstream os;
          if (target)
          {
            os << this->label(*target) << " is back on the bus but could not be configured again";
          }
          else
          {
            os << "a matching USB device at bus " << where.first << " address " << where.second
               << " (perhaps a lost device back) could not be identified";
          }
          os << ": " << what << ". It is tried again every "
             << formatSeconds(this->Options.hotplugInterval)
             << "; unplug it and plug it in again if it stays "
             << (unanswered ? "silent" : "refused");
          this->emit(Event::Kind::RejoinFailed, target ? target->index : -1, os.str());
        }
        this->closeProbe(probe);
        for (auto& d : this->Devices)
        {
          if (d->handle && d->state == State::Handshake)
          {
            d->state = State::Losing;
            this->release(*d);
          }
        }
      }
    }
    libusb_free_device_list(list, 1);
    // Forget foreign devices and failed returns that left the bus (their
    // address may be reused); only after a look at the whole bus.
    for (auto* seen : { &this->Foreign, &this->FailedReturns })
    {
      for (auto it = seen->begin(); i == n && it != seen->end();)
      {
        it = present.count(*it) ? std::next(it) : seen->erase(it);
      }
    }
  }

  void closeProbe(Device& probe)
  {
    if (probe.handle)
    {
      libusb_release_interface(probe.handle, probe.interfaceNumber);
      libusb_close(probe.handle);
      probe.handle = nullptr;
    }
    probe.state = State::Closed;
  }

  /// Moves the connection of a probe record into a session device.
  void adopt(Device& target, Device& probe)
  {
    target.bus = probe.bus;
    target.address = probe.address;
    target.handle = probe.handle;
    target.interfaceNumber = probe.interfaceNumber;
    target.epIn = probe.epIn;
    target.epOut = probe.epOut;
    probe.handle = nullptr;
    probe.state = State::Closed;
    this->newParser(target); // new connection, new parser; old counts kept
    // The probe's parser consumed the GoToConfig and DeviceID replies only.
    target.state = State::Handshake;
    target.hasLastCounter = false;
    target.forwardRaw = false;
  }

  void run()
  {
    while (!this->StopRequested)
    {
      timeval tv;
      tv.tv_sec = 0;
      tv.tv_usec = 20000;
      libusb_handle_events_timeout_completed(this->Context, &tv, nullptr);
      const double now = hostNow();
      for (auto& d : this->Devices)
      {
        this->checkDevice(*d, now);
      }
      if (now >= this->NextPoll)
      {
        this->NextPoll = now + this->Options.hotplugInterval;
        if (this->anyLost())
        {
          this->pollRejoin();
        }
      }
    }
    this->shutdown();
  }

  /// GoToConfig best effort, cancel, wait (bounded) for the callbacks, close.
  void shutdown()
  {
    this->StopRequested = true;
    for (auto& d : this->Devices)
    {
      const bool streaming = d->state == State::Streaming;
      if (streaming || d->state == State::Handshake)
      {
        d->state = State::Losing; // nothing decoded or resubmitted from here on
      }
      if (streaming && d->handle)
      {
        xbus::Frame f;
        f.mid = xbus::mid::GoToConfig;
        auto bytes = xbus::encode(f);
        int sent = 0;
        libusb_bulk_transfer(
          d->handle, d->epOut, bytes.data(), static_cast<int>(bytes.size()), &sent, 200);
      }
      if (d->state == State::Losing)
      {
        for (auto& tr : d->transfers)
        {
          if (tr->inFlight)
          {
            libusb_cancel_transfer(tr->usb);
          }
        }
      }
    }
    const double deadline = hostNow() + this->Options.stopTimeout;
    auto pending = [this]
    {
      int n = 0;
      for (auto& d : this->Devices)
      {
        n += d->inFlight;
      }
      return n;
    };
    while (pending() > 0 && hostNow() < deadline)
    {
      timeval tv;
      tv.tv_sec = 0;
      tv.tv_usec = 10000;
      libusb_handle_events_timeout_completed(this->Context, &tv, nullptr);
    }
    for (auto& d : this->Devices)
    {
      if (d->inFlight == 0)
      {
        this->release(*d);
      }
      this->publish(*d);
    }
  }

  /// Frees whatever is left (after the worker has stopped).
  void teardown()
  {
    bool leaked = false;
    for (auto& d : this->Devices)
    {
      if (d->inFlight > 0)
      {
        leaked = true; // libusb still owns them; freeing would be a use-after-free
        continue;
      }
      this->release(*d);
    }
    if (this->Context && !leaked)
    {
      libusb_exit(this->Context);
    }
    this->Context = nullptr;
  }
};

UsbXBusDriver::UsbXBusDriver(UsbXBusOptions options)
  : Options(std::move(options))
{
}

UsbXBusDriver::~UsbXBusDriver()
{
  this->stop();
}

std::vector<std::pair<std::uint16_t, std::uint16_t>> UsbXBusDriver::outputConfiguration(
  const UsbXBusOptions& options)
{
  const auto hz =
    static_cast<std::uint16_t>(std::lround(std::min(2000.0, std::max(1.0, options.rate))));
  std::vector<std::pair<std::uint16_t, std::uint16_t>> items;
  items.emplace_back(xbus::did::PacketCounter, 0xFFFF);
  items.emplace_back(xbus::did::SampleTimeFine, 0xFFFF);
  if (options.quaternion)
  {
    items.emplace_back(xbus::did::Quaternion, hz);
  }
  if (options.acceleration)
  {
    items.emplace_back(xbus::did::Acceleration, hz);
  }
  if (options.rateOfTurn)
  {
    items.emplace_back(xbus::did::RateOfTurn, hz);
  }
  if (options.magneticField)
  {
    items.emplace_back(xbus::did::MagneticField, hz);
  }
  return items;
}

std::vector<UsbXBusListing> listUsbXBusDevices(
  const std::vector<std::pair<std::uint16_t, std::uint16_t>>& usbIds)
{
  libusb_context* ctx = nullptr;
  const int r = libusb_init(&ctx);
  if (r != 0)
  {
    throw DriverError(std::string("USB XBus: libusb cannot start (") + libusb_error_name(r) + ")");
  }
  std::vector<UsbXBusListing> out;
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  for (ssize_t i = 0; i < n; ++i)
  {
    libusb_device_descriptor desc;
    if (libusb_get_device_descriptor(list[i], &desc) == 0 &&
      matches(usbIds, desc.idVendor, desc.idProduct))
    {
      UsbXBusListing l;
      l.bus = libusb_get_bus_number(list[i]);
      l.address = libusb_get_device_address(list[i]);
      l.vendor = desc.idVendor;
      l.product = desc.idProduct;
      out.push_back(l);
    }
  }
  if (n >= 0)
  {
    libusb_free_device_list(list, 1);
  }
  libusb_exit(ctx);
  std::sort(out.begin(), out.end(),
    [](const UsbXBusListing& a, const UsbXBusListing& b)
    { return std::make_pair(a.bus, a.address) < std::make_pair(b.bus, b.address); });
  return out;
}

void UsbXBusDriver::start(Sink& sink)
{
  this->stop();
  if (!(this->Options.rate >= 1.0 && this->Options.rate <= 2000.0))
  {
    throw DriverError("USB XBus: the rate must be between 1 and 2000 Hz (got " +
      std::to_string(this->Options.rate) + ")");
  }
  const auto& o = this->Options;
  if (!(o.stallTimeout > 0) || !(o.commandTimeout > 0) || !(o.hotplugInterval > 0) ||
    !(o.errorReportInterval >= 0) || !(o.stopTimeout > 0))
  {
    throw DriverError(
      "USB XBus: stall timeout, command timeout, hot-plug interval and stop timeout "
      "must be positive (and the error report interval not negative)");
  }
  if (!o.acceleration && !o.rateOfTurn && !o.magneticField && !o.quaternion)
  {
    throw DriverError(
      "USB XBus: no signal selected (acceleration, rate of turn, magnetic field, quaternion)");
  }
  auto p = std::make_unique<Impl>();
  p->Options = this->Options;
  p->SinkPtr = &sink;
  int r = libusb_init(&p->Context);
  if (r != 0)
  {
    throw DriverError(std::string("USB XBus: libusb cannot start (") + libusb_error_name(r) + ")");
  }
  try
  {
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(p->Context, &list);
    if (n < 0)
    {
      throw DriverError(std::string("USB XBus: cannot list the USB devices (") +
        libusb_error_name(static_cast<int>(n)) + ")");
    }
    std::vector<libusb_device*> found;
    for (ssize_t i = 0; i < n; ++i)
    {
      libusb_device_descriptor desc;
      if (libusb_get_device_descriptor(list[i], &desc) == 0 &&
        matches(this->Options.usbIds, desc.idVendor, desc.idProduct))
      {
        found.push_back(list[i]);
      }
    }
    std::sort(found.begin(), found.end(),
      [](libusb_device* a, libusb_device* b)
      {
        return std::make_pair(libusb_get_bus_number(a), libusb_get_device_address(a)) <
          std::make_pair(libusb_get_bus_number(b), libusb_get_device_address(b));
      });
    try
    {
      for (libusb_device* dev : found)
      {
        auto d = std::make_unique<Impl::Device>();
        d->index = static_cast<int>(p->Devices.size());
        p->Devices.push_back(std::move(d));
        Impl::Device& dd = *p->Devices.back();
        p->open(dd, dev);
        dd.info.id = p->identify(dd);
        p->configure(dd);
      }
    }
    catch (...)
    {
      libusb_free_device_list(list, 1);
      throw;
    }
    libusb_free_device_list(list, 1);
    if (p->Devices.empty())
    {
      std::ostringstream os;
      os << "USB XBus: no Xsens device found (looked for";
      for (const auto& id : this->Options.usbIds)
      {
        os << " " << hex16(id.first) << ":" << hex16(id.second);
      }
      os << ")";
      throw DriverError(os.str());
    }
    // Tracked points: the mapping, else the thesis's points in order, else the id.
    std::set<std::string> used;
    for (auto& d : p->Devices)
    {
      for (const auto& m : this->Options.mapping)
      {
        if (upper(m.first) == d->info.id)
        {
          d->info.point = m.second;
          used.insert(m.second);
        }
      }
    }
    const auto& names = trackedPointNames();
    std::size_t next = 0;
    for (auto& d : p->Devices)
    {
      if (!d->info.point.empty())
      {
        continue;
      }
      while (next < names.size() && used.count(names[next]))
      {
        ++next;
      }
      d->info.point = next < names.size() ? names[next++] : d->info.id;
      used.insert(d->info.point);
    }
    {
      std::lock_guard<std::mutex> lock(p->StatsMutex);
      p->Snapshot.assign(p->Devices.size(), UsbXBusDeviceStats());
      p->Infos.clear();
      for (auto& d : p->Devices)
      {
        p->Infos.push_back(d->info);
      }
    }
    for (auto& d : p->Devices)
    {
      p->goToMeasurement(*d);
      p->startTransfers(*d);
      p->publish(*d);
    }
  }
  catch (...)
  {
    p->shutdown();
    p->teardown();
    throw;
  }
  p->NextPoll = hostNow() + this->Options.hotplugInterval;
  p->Running = true;
  Impl* raw = p.get();
  this->P = std::move(p);
  this->P->Worker = std::thread([raw] { raw->run(); });
}

void UsbXBusDriver::stop()
{
  if (!this->P)
  {
    return;
  }
  this->P->StopRequested = true;
  if (this->P->Worker.joinable())
  {
    this->P->Worker.join();
  }
  this->P->teardown();
  this->P->Running = false;
  // Keep the final counters and devices for stats()/devices() after stop.
  auto keep = std::make_unique<Impl>();
  {
    std::lock_guard<std::mutex> lock(this->P->StatsMutex);
    keep->Snapshot = this->P->Snapshot;
    keep->Infos = this->P->Infos;
  }
  keep->Devices.clear();
  keep->StopRequested = true;
  this->P = std::move(keep);
}

bool UsbXBusDriver::running() const
{
  return this->P && this->P->Running;
}

std::vector<DeviceInfo> UsbXBusDriver::devices() const
{
  if (!this->P)
  {
    return {};
  }
  std::lock_guard<std::mutex> lock(this->P->StatsMutex);
  return this->P->Infos;
}

std::vector<UsbXBusDeviceStats> UsbXBusDriver::deviceStats() const
{
  if (!this->P)
  {
    return {};
  }
  std::lock_guard<std::mutex> lock(this->P->StatsMutex);
  return this->P->Snapshot;
}

DriverStats UsbXBusDriver::stats() const
{
  DriverStats s;
  for (const auto& d : this->deviceStats())
  {
    s.samples += d.samples;
    s.packetErrors += d.parser.errors() + d.deviceErrors;
    s.counterGaps += d.counterGaps;
    s.timeouts += d.timeouts;
    s.deviceLosses += d.losses;
  }
  return s;
}

} // namespace live
} // namespace imu
