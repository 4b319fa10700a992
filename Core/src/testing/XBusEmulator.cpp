// SPDX-License-Identifier: BSD-3-Clause
// The emulated MTi of XBusEmulator.h. Written by hand: umockdev provides the
// usbfs plumbing (the preload library forwards every ioctl on the device node
// to this handler), nothing packaged emulates an Xsens device.
#include "XBusEmulator.h"

#include <umockdev.h>

#include <sys/ioctl.h>

#include <linux/usbdevice_fs.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <deque>
#include <stdexcept>

namespace imu
{
namespace usbemu
{

namespace
{

// XBus message ids the emulated device answers (kept here, not taken from the
// codec under test).
constexpr std::uint8_t MidReqDID = 0x00, MidDeviceID = 0x01, MidGoToMeasurement = 0x10,
                       MidReqProductCode = 0x1C, MidGoToConfig = 0x30, MidMTData2 = 0x36,
                       MidError = 0x42, MidSetOutputConfiguration = 0xC0;

void put16(std::vector<std::uint8_t>& out, unsigned v)
{
  out.push_back(static_cast<std::uint8_t>((v >> 8) & 0xFF));
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
}

void put32(std::vector<std::uint8_t>& out, std::uint32_t v)
{
  put16(out, v >> 16);
  put16(out, v & 0xFFFF);
}

void putFloat(std::vector<std::uint8_t>& out, float f)
{
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  put32(out, u);
}

/// 0xFA, BID 0xFF, MID, LEN (extended when > 254), payload, checksum.
std::vector<std::uint8_t> frame(std::uint8_t mid, const std::vector<std::uint8_t>& payload)
{
  std::vector<std::uint8_t> out = { 0xFA, 0xFF, mid };
  if (payload.size() < 255)
  {
    out.push_back(static_cast<std::uint8_t>(payload.size()));
  }
  else
  {
    out.push_back(0xFF);
    put16(out, static_cast<unsigned>(payload.size()));
  }
  out.insert(out.end(), payload.begin(), payload.end());
  unsigned sum = 0;
  for (std::size_t i = 1; i < out.size(); ++i)
  {
    sum += out[i];
  }
  out.push_back(static_cast<std::uint8_t>((256 - (sum & 0xFF)) & 0xFF));
  return out;
}

std::string descriptorsHex(std::uint16_t vendor, std::uint16_t product)
{
  const std::uint8_t d[] = {
    // device: USB 2.0, class per interface, EP0 64, vendor, product, bcdDevice 1.00
    0x12, 0x01, 0x00, 0x02, 0x00, 0x00, 0x00, 0x40, static_cast<std::uint8_t>(vendor & 0xFF),
    static_cast<std::uint8_t>(vendor >> 8), static_cast<std::uint8_t>(product & 0xFF),
    static_cast<std::uint8_t>(product >> 8), 0x00, 0x01, 0x01, 0x02, 0x03, 0x01,
    // configuration 1: 32 bytes, 1 interface, bus powered, 100 mA
    0x09, 0x02, 0x20, 0x00, 0x01, 0x01, 0x00, 0x80, 0x32,
    // interface 0: 2 endpoints, vendor class
    0x09, 0x04, 0x00, 0x00, 0x02, 0xFF, 0x00, 0x00, 0x00,
    // bulk IN 0x81 and bulk OUT 0x02, 64 bytes
    0x07, 0x05, 0x81, 0x02, 0x40, 0x00, 0x00, 0x07, 0x05, 0x02, 0x02, 0x40, 0x00, 0x00
  };
  std::string s;
  char buf[4];
  for (auto b : d)
  {
    std::snprintf(buf, sizeof(buf), "%02X", static_cast<unsigned>(b));
    s += buf;
  }
  return s;
}

/// The .umockdev description of one MTi-30 style device (umockdev-record's
/// format: P: sysfs path, N: device node with its contents, E: udev
/// properties, A: sysfs attributes, H: binary attributes in hex).
std::string describeDevice(const XBusEmulatorOptions& o, int k, std::uint32_t id, int devnum)
{
  char node[32], idHex[16], vid[8], pid[8];
  std::snprintf(node, sizeof(node), "bus/usb/%03d/%03d", o.bus, devnum);
  std::snprintf(idHex, sizeof(idHex), "%08X", id);
  std::snprintf(vid, sizeof(vid), "%04x", o.vendor);
  std::snprintf(pid, sizeof(pid), "%04x", o.product);
  const std::string hex = descriptorsHex(o.vendor, o.product);
  const std::string port = std::to_string(o.bus) + "-" + std::to_string(k + 1);
  const int minor = (o.bus - 1) * 128 + devnum - 1;
  std::string s;
  s += "P: /devices/pci0000:00/0000:00:14.0/usb" + std::to_string(o.bus) + "/" + port + "\n";
  s += std::string("N: ") + node + "=" + hex + "\n";
  s += std::string("E: DEVNAME=/dev/") + node + "\n";
  s += "E: DEVTYPE=usb_device\nE: DRIVER=usb\n";
  char productProperty[32]; // the kernel's PRODUCT=%x/%x/%x (vendor, product, bcdDevice)
  std::snprintf(productProperty, sizeof(productProperty), "%x/%x/100", o.vendor, o.product);
  s += std::string("E: PRODUCT=") + productProperty + "\n";
  s += "E: TYPE=0/0/0\n";
  char num[16];
  std::snprintf(num, sizeof(num), "%03d", o.bus);
  s += std::string("E: BUSNUM=") + num + "\n";
  std::snprintf(num, sizeof(num), "%03d", devnum);
  s += std::string("E: DEVNUM=") + num + "\n";
  s += "E: MAJOR=189\nE: MINOR=" + std::to_string(minor) + "\nE: SUBSYSTEM=usb\n";
  s += std::string("E: ID_VENDOR_ID=") + vid + "\nE: ID_MODEL_ID=" + pid + "\n";
  s += std::string("E: ID_SERIAL=Xsens_MTi-30_") + idHex + "\n";
  s += "A: authorized=1\nA: bConfigurationValue=1\nA: bDeviceClass=00\nA: bDeviceProtocol=00\n";
  s +=
    "A: bDeviceSubClass=00\nA: bMaxPacketSize0=64\nA: bNumConfigurations=1\nA: bNumInterfaces= 1\n";
  s += "A: bcdDevice=0100\nA: bmAttributes=80\nA: busnum=" + std::to_string(o.bus) + "\n";
  s += "A: dev=189:" + std::to_string(minor) + "\nA: devnum=" + std::to_string(devnum) + "\n";
  s += "A: devpath=" + std::to_string(k + 1) + "\n";
  s += std::string("A: idProduct=") + pid + "\nA: idVendor=" + vid + "\n";
  s += "A: manufacturer=Xsens\nA: product=MTi-30 AHRS\n";
  s += std::string("A: serial=") + idHex + "\nA: speed=12\nA: version= 2.00\n";
  s += "H: descriptors=" + hex + "\n";
  return s;
}

} // namespace

struct XBusEmulator::DeviceState
{
  XBusEmulator* owner = nullptr;
  int index = 0;
  std::uint32_t id = 0;
  std::string sysfs;
  std::string devnode; ///< "/dev/bus/usb/001/002"
  int address = 0;
  UMockdevIoctlBase* handler = nullptr;
  bool attached = false;
  bool present = false;

  mutable std::mutex mutex;
  struct Urb
  {
    UMockdevIoctlData* urb = nullptr;    ///< our reference
    UMockdevIoctlData* buffer = nullptr; ///< owned by urb (child), may be null
    UMockdevIoctlClient* client = nullptr;
  };
  std::deque<Urb> pendingIn;
  std::deque<Urb> done; ///< completed (OUT, discarded, failed) waiting to be reaped
  std::vector<std::uint8_t> commandBytes;
  std::deque<std::uint8_t> out; ///< bytes waiting for bulk IN URBs
  EmulatedDeviceLog log;
  std::vector<std::pair<std::uint16_t, std::uint16_t>> config;
  double rate = 100.0;
  std::int64_t t0 = 0; ///< g_get_monotonic_time() at GoToMeasurement (us)
  std::uint64_t nextFrame = 0;
  std::uint64_t dueBase = 0; ///< frames already due when the clock restarted
  bool stalled = false;
  bool silent = false;
  int hangMid = -1;
  std::map<std::uint64_t, std::vector<Fault>> faults;

  // Everything below runs with `mutex` held.
  void reply(std::uint8_t mid, const std::vector<std::uint8_t>& payload)
  {
    const auto f = frame(mid, payload);
    this->out.insert(this->out.end(), f.begin(), f.end());
  }

  void command(std::uint8_t mid, const std::vector<std::uint8_t>& payload)
  {
    this->log.commands.push_back({ mid, payload });
    if (this->hangMid == mid)
    {
      this->log.hung = true; // firmware stuck: nothing answered until a power cycle
    }
    if (this->owner->Options.silent || this->silent || this->log.hung)
    {
      return;
    }
    switch (mid)
    {
      case MidGoToConfig:
        this->log.measuring = false;
        this->reply(mid + 1, {});
        break;
      case MidReqDID:
      {
        std::vector<std::uint8_t> p;
        put32(p, this->id);
        this->reply(MidDeviceID, p);
        break;
      }
      case MidReqProductCode:
      {
        const std::string& code = this->owner->Options.productCode;
        this->reply(mid + 1, std::vector<std::uint8_t>(code.begin(), code.end()));
        break;
      }
      case MidSetOutputConfiguration:
        if (this->log.measuring || payload.size() % 4 != 0)
        {
          this->reply(MidError, { 0x04 });
          break;
        }
        this->log.outputConfiguration = payload;
        this->config.clear();
        this->rate = 0;
        for (std::size_t i = 0; i + 3 < payload.size(); i += 4)
        {
          const std::uint16_t did = static_cast<std::uint16_t>((payload[i] << 8) | payload[i + 1]);
          const std::uint16_t hz =
            static_cast<std::uint16_t>((payload[i + 2] << 8) | payload[i + 3]);
          this->config.emplace_back(did, hz);
          if (hz != 0xFFFF && hz != 0)
          {
            this->rate = std::max(this->rate, static_cast<double>(hz));
          }
        }
        if (this->rate <= 0)
        {
          this->rate = 100;
        }
        this->reply(mid + 1, payload); // the ack echoes the applied configuration
        break;
      case MidGoToMeasurement:
        if (this->config.empty())
        {
          this->reply(MidError, { 0x04 });
          break;
        }
        this->log.measuring = true;
        this->t0 = g_get_monotonic_time();
        this->dueBase = this->nextFrame;
        this->reply(mid + 1, {});
        break;
      default:
        this->reply(MidError, { 0x03 });
        break;
    }
  }

  /// Splits the OUT byte stream into frames (valid checksums only).
  void onOutBytes(const std::uint8_t* p, std::size_t n)
  {
    this->commandBytes.insert(this->commandBytes.end(), p, p + n);
    auto& b = this->commandBytes;
    while (true)
    {
      auto start = std::find(b.begin(), b.end(), static_cast<std::uint8_t>(0xFA));
      b.erase(b.begin(), start);
      if (b.size() < 5)
      {
        return;
      }
      std::size_t header = 4, len = b[3];
      if (len == 0xFF)
      {
        if (b.size() < 7)
        {
          return;
        }
        len = (static_cast<std::size_t>(b[4]) << 8) | b[5];
        header = 6;
      }
      if (b.size() < header + len + 1)
      {
        return;
      }
      unsigned sum = 0;
      for (std::size_t i = 1; i < header + len + 1; ++i)
      {
        sum += b[i];
      }
      if ((sum & 0xFF) != 0)
      {
        b.erase(b.begin()); // not a frame: look for the next preamble
        continue;
      }
      const std::uint8_t mid = b[2];
      std::vector<std::uint8_t> payload(b.begin() + static_cast<std::ptrdiff_t>(header),
        b.begin() + static_cast<std::ptrdiff_t>(header + len));
      b.erase(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(header + len + 1));
      this->command(mid, payload);
    }
  }

  /// The values of frame number n (the caller's source, else the built-in signal).
  Values values(std::uint64_t n) const
  {
    const auto& source = this->owner->Options.source;
    return source ? source(this->index, n) : XBusEmulator::signal(this->index, n, this->rate);
  }

  std::vector<std::uint8_t> mtdata2(std::uint64_t n, const Values& v, bool extraItem) const
  {
    std::vector<std::uint8_t> p;
    for (const auto& item : this->config)
    {
      const std::uint16_t did = item.first;
      switch (did & 0xFFF0)
      {
        case 0x1020:
          put16(p, did);
          p.push_back(2);
          put16(p, static_cast<unsigned>(n & 0xFFFF));
          break;
        case 0x1060:
          put16(p, did);
          p.push_back(4);
          put32(p, static_cast<std::uint32_t>(std::llround(n * 10000.0 / this->rate)));
          break;
        case 0x2010:
          put16(p, did);
          p.push_back(16);
          for (float f : v.quat)
          {
            putFloat(p, f);
          }
          break;
        case 0x4020:
          if (extraItem)
          {
            put16(p, 0x7770);
            p.push_back(4);
            put32(p, 0xDEADBEEF);
          }
          put16(p, did);
          p.push_back(12);
          for (float f : v.acc)
          {
            putFloat(p, f);
          }
          break;
        case 0x8020:
          put16(p, did);
          p.push_back(12);
          for (float f : v.gyr)
          {
            putFloat(p, f);
          }
          break;
        case 0xC020:
          put16(p, did);
          p.push_back(12);
          for (float f : v.mag)
          {
            putFloat(p, f);
          }
          break;
        default:
          break; // not emulated: not sent
      }
    }
    return p;
  }

  /// Appends the MTData2 frames that are due by now (bounded by `room` bytes).
  void generate(std::size_t room)
  {
    if (!this->log.measuring || this->stalled || this->log.unplugged)
    {
      return;
    }
    const double elapsed =
      (g_get_monotonic_time() - this->t0) * 1e-6 * this->owner->Options.timeScale;
    const std::uint64_t due =
      this->dueBase + static_cast<std::uint64_t>(std::floor(elapsed * this->rate)) + 1;
    while (this->nextFrame < due && this->out.size() < room)
    {
      const std::uint64_t n = this->nextFrame++;
      ++this->log.framesGenerated;
      const Values v = this->values(n); // once per frame number, even when a fault skips it
      std::vector<Fault> fs;
      auto it = this->faults.find(n);
      if (it != this->faults.end())
      {
        fs = it->second;
        this->faults.erase(it);
      }
      bool skip = false, badChecksum = false, extraItem = false, corrupt = false;
      for (Fault f : fs)
      {
        ++this->log.faultsInjected;
        switch (f)
        {
          case Fault::SkipCounter:
            skip = true;
            break;
          case Fault::BadChecksum:
            badChecksum = true;
            break;
          case Fault::UnknownDataId:
            extraItem = true;
            break;
          case Fault::BadLength:
          {
            const std::uint8_t junk[] = { 0xFA, 0xFF, 0x36, 0xFF, 0x7F, 0xFF, 0x01, 0x02 };
            this->out.insert(this->out.end(), std::begin(junk), std::end(junk));
            break;
          }
          case Fault::UnknownMid:
          {
            const auto f7b = frame(0x7B, { 1, 2, 3 });
            this->out.insert(this->out.end(), f7b.begin(), f7b.end());
            break;
          }
          case Fault::Truncated:
          {
            const auto whole = frame(MidMTData2, this->mtdata2(n, v, false));
            this->out.insert(this->out.end(), whole.begin(),
              whole.begin() + static_cast<std::ptrdiff_t>(whole.size() / 2));
            break;
          }
          case Fault::DeviceError:
          {
            const auto e = frame(MidError, { 0x03 });
            this->out.insert(this->out.end(), e.begin(), e.end());
            break;
          }
          case Fault::Corrupt:
            corrupt = true;
            break;
          case Fault::Garbage:
          {
            // A xorshift sequence seeded by the frame number: reproducible
            // noise, with a preamble byte every 8 bytes so the parser has to
            // try (and reject) false frames starting inside it.
            std::uint32_t x = static_cast<std::uint32_t>(n * 2654435761u) | 1u;
            for (int i = 0; i < 32; ++i)
            {
              x ^= x << 13;
              x ^= x >> 17;
              x ^= x << 5;
              this->out.push_back(i % 8 == 3 ? 0xFA : static_cast<std::uint8_t>(x & 0xFF));
            }
            break;
          }
        }
      }
      if (skip)
      {
        continue;
      }
      auto f = frame(MidMTData2, this->mtdata2(n, v, extraItem));
      if (badChecksum)
      {
        f.back() = static_cast<std::uint8_t>(f.back() + 1);
      }
      else if (corrupt)
      {
        // One payload byte flipped (past the 4-byte header): the sum changes,
        // so the checksum fails and the frame is lost, as on a noisy link.
        const std::size_t at = 4 + static_cast<std::size_t>(n % (f.size() - 5));
        f[at] = static_cast<std::uint8_t>(f[at] ^ 0x5A);
      }
      if (!badChecksum && !corrupt)
      {
        ++this->log.framesSent;
      }
      this->out.insert(this->out.end(), f.begin(), f.end());
    }
  }

  void dropUrbs(std::deque<Urb>& q, UMockdevIoctlClient* client)
  {
    for (auto it = q.begin(); it != q.end();)
    {
      if (!client || it->client == client)
      {
        g_object_unref(it->urb);
        it = q.erase(it);
      }
      else
      {
        ++it;
      }
    }
  }

  static usbdevfs_urb* urbOf(const Urb& u) { return reinterpret_cast<usbdevfs_urb*>(u.urb->data); }

  gboolean handle(UMockdevIoctlClient* client)
  {
    const gulong request = umockdev_ioctl_client_get_request(client);
    UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
    std::lock_guard<std::mutex> lock(this->mutex);
    GError* error = nullptr;
    switch (request)
    {
      case USBDEVFS_GET_CAPABILITIES:
      {
        UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(std::uint32_t), &error);
        if (!d)
        {
          break;
        }
        const std::uint32_t caps = USBDEVFS_CAP_BULK_CONTINUATION |
          USBDEVFS_CAP_NO_PACKET_SIZE_LIM | USBDEVFS_CAP_REAP_AFTER_DISCONNECT |
          USBDEVFS_CAP_ZERO_PACKET;
        std::memcpy(d->data, &caps, sizeof(caps));
        g_object_unref(d);
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
      }
      case USBDEVFS_CLAIMINTERFACE:
      case USBDEVFS_RELEASEINTERFACE:
      case USBDEVFS_CLEAR_HALT:
      case USBDEVFS_RESETEP:
      case USBDEVFS_SETINTERFACE:
      case USBDEVFS_SETCONFIGURATION:
      case USBDEVFS_RESET:
        if (this->log.unplugged)
        {
          umockdev_ioctl_client_complete(client, -1, ENODEV);
        }
        else
        {
          umockdev_ioctl_client_complete(client, 0, 0);
        }
        return TRUE;
      case USBDEVFS_GETDRIVER:
        umockdev_ioctl_client_complete(client, -1, ENODATA); // no kernel driver bound
        return TRUE;
      case USBDEVFS_SUBMITURB:
      {
        if (this->log.unplugged)
        {
          umockdev_ioctl_client_complete(client, -1, ENODEV);
          return TRUE;
        }
        Urb u;
        u.client = client;
        u.urb = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_urb), &error);
        if (!u.urb)
        {
          break;
        }
        usbdevfs_urb* urb = urbOf(u);
        if (urb->type != USBDEVFS_URB_TYPE_BULK || urb->buffer_length < 0)
        {
          g_object_unref(u.urb);
          umockdev_ioctl_client_complete(client, -1, EINVAL);
          return TRUE;
        }
        if (urb->buffer_length > 0)
        {
          u.buffer = umockdev_ioctl_data_resolve(
            u.urb, offsetof(usbdevfs_urb, buffer), static_cast<gsize>(urb->buffer_length), &error);
          if (!u.buffer)
          {
            g_object_unref(u.urb);
            break;
          }
          g_object_unref(u.buffer); // the urb keeps it as a child
        }
        ++this->log.urbsSubmitted;
        if (urb->endpoint & 0x80)
        {
          this->pendingIn.push_back(u);
        }
        else
        {
          if (u.buffer)
          {
            this->onOutBytes(u.buffer->data, static_cast<std::size_t>(urb->buffer_length));
          }
          urb->actual_length = urb->buffer_length;
          urb->status = 0;
          this->done.push_back(u);
        }
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
      }
      case USBDEVFS_DISCARDURB:
      {
        gulong target = 0;
        std::memcpy(&target, arg->data, sizeof(target));
        for (auto it = this->pendingIn.begin(); it != this->pendingIn.end(); ++it)
        {
          if (it->urb->client_addr == target && it->client == client)
          {
            urbOf(*it)->status = -ENOENT;
            urbOf(*it)->actual_length = 0;
            this->done.push_back(*it);
            this->pendingIn.erase(it);
            ++this->log.urbsDiscarded;
            umockdev_ioctl_client_complete(client, 0, 0);
            return TRUE;
          }
        }
        umockdev_ioctl_client_complete(client, -1, EINVAL);
        return TRUE;
      }
      case USBDEVFS_REAPURB:
      case USBDEVFS_REAPURBNDELAY:
      {
        Urb u;
        bool found = false;
        for (auto it = this->done.begin(); it != this->done.end(); ++it)
        {
          if (it->client == client)
          {
            u = *it;
            this->done.erase(it);
            found = true;
            break;
          }
        }
        if (!found)
        {
          for (auto it = this->pendingIn.begin(); it != this->pendingIn.end(); ++it)
          {
            if (it->client != client)
            {
              continue;
            }
            usbdevfs_urb* urb = urbOf(*it);
            if (this->log.unplugged)
            {
              urb->status = -ENODEV;
              urb->actual_length = 0;
            }
            else
            {
              const std::size_t len = static_cast<std::size_t>(urb->buffer_length);
              const std::size_t cap = this->owner->Options.maxBytesPerTransfer > 0
                ? std::min(len, static_cast<std::size_t>(this->owner->Options.maxBytesPerTransfer))
                : len;
              this->generate(cap);
              if (this->out.empty() || cap == 0)
              {
                break; // nothing to send yet
              }
              const std::size_t n = std::min(cap, this->out.size());
              std::copy(this->out.begin(), this->out.begin() + static_cast<std::ptrdiff_t>(n),
                it->buffer->data);
              this->out.erase(
                this->out.begin(), this->out.begin() + static_cast<std::ptrdiff_t>(n));
              urb->status = 0;
              urb->actual_length = static_cast<int>(n);
            }
            u = *it;
            this->pendingIn.erase(it);
            found = true;
            break;
          }
        }
        if (!found)
        {
          umockdev_ioctl_client_complete(client, -1, this->log.unplugged ? ENODEV : EAGAIN);
          return TRUE;
        }
        UMockdevIoctlData* slot = umockdev_ioctl_data_resolve(arg, 0, sizeof(void*), &error);
        if (!slot)
        {
          g_object_unref(u.urb);
          break;
        }
        umockdev_ioctl_data_set_ptr(slot, 0, u.urb);
        g_object_unref(slot);
        g_object_unref(u.urb); // the reply holds it until it is flushed
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
      }
      default:
        umockdev_ioctl_client_complete(client, -1, ENOTTY);
        return TRUE;
    }
    // Resolving client memory failed.
    if (error)
    {
      g_warning("XBusEmulator: %s", error->message);
      g_error_free(error);
    }
    umockdev_ioctl_client_complete(client, -1, EFAULT);
    return TRUE;
  }

  void connected(UMockdevIoctlClient*)
  {
    std::lock_guard<std::mutex> lock(this->mutex);
    ++this->log.connections;
  }

  void vanished(UMockdevIoctlClient* client)
  {
    std::lock_guard<std::mutex> lock(this->mutex);
    this->dropUrbs(this->pendingIn, client);
    this->dropUrbs(this->done, client);
  }

  static gboolean onIoctl(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer self)
  {
    return static_cast<DeviceState*>(self)->handle(client);
  }
  static void onConnected(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer self)
  {
    static_cast<DeviceState*>(self)->connected(client);
  }
  static void onVanished(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer self)
  {
    static_cast<DeviceState*>(self)->vanished(client);
  }
};

XBusEmulator::XBusEmulator(UMockdevTestbed* testbed, int devices, XBusEmulatorOptions options)
  : Testbed(testbed)
  , Options(std::move(options))
{
  if (!testbed || devices < 1 || devices > 100)
  {
    throw std::invalid_argument("XBusEmulator: needs a testbed and 1..100 devices");
  }
  for (int k = 0; k < devices; ++k)
  {
    auto d = std::make_unique<DeviceState>();
    d->owner = this;
    d->index = k;
    d->id = this->Options.firstDeviceId + static_cast<std::uint32_t>(k);
    d->sysfs = "/sys/devices/pci0000:00/0000:00:14.0/usb" + std::to_string(this->Options.bus) +
      "/" + std::to_string(this->Options.bus) + "-" + std::to_string(k + 1);
    d->address = this->Options.firstAddress + k;
    d->devnode = this->nodePath(d->address);
    this->Devices.push_back(std::move(d));
  }
}

XBusEmulator::~XBusEmulator()
{
  this->stop();
}

void XBusEmulator::createNode(int k)
{
  // umockdev's preload library (0.17.16, ioctl_emulate_open) connects an
  // ioctl socket for every open of an emulated node and keeps it even when
  // the open itself failed (it does not check for fd -1): 2 descriptors and
  // one slot of its 50-entry fd table are lost each time, and the process is
  // ended when the table is full. libusb opens a node that is not there
  // whenever it lists a device being added (umockdev writes the sysfs entry
  // before the node) or one just removed (its device list drops it only when
  // the "remove" uevent is handled). So the node file is made before the
  // device is added, and left in place when it is unplugged: a stale open
  // then succeeds, and the handler answers its requests with ENODEV, which
  // the driver handles like the kernel's ENOENT.
  const DeviceState& d = *this->Devices[k];
  gchar* root = umockdev_testbed_get_root_dir(this->Testbed); // a new string (g_free)
  const std::string node = std::string(root) + d.devnode;
  g_free(root);
  const std::string hex = descriptorsHex(this->Options.vendor, this->Options.product);
  std::string bytes;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
  {
    bytes.push_back(static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  }
  g_mkdir_with_parents(node.substr(0, node.rfind('/')).c_str(), 0755);
  g_file_set_contents(node.c_str(), bytes.data(), static_cast<gssize>(bytes.size()), nullptr);
}

void XBusEmulator::add(int k)
{
  DeviceState& d = *this->Devices[k];
  GError* error = nullptr;
  const std::string desc = describeDevice(this->Options, k, d.id, d.address);
  this->createNode(k); // before the device: see createNode()
  if (!umockdev_testbed_add_from_string(this->Testbed, desc.c_str(), &error))
  {
    const std::string msg = error ? error->message : "unknown error";
    if (error)
    {
      g_error_free(error);
    }
    throw std::runtime_error("XBusEmulator: cannot add device: " + msg);
  }
  d.present = true;
}

void XBusEmulator::start()
{
  if (this->Started)
  {
    return;
  }
  for (int k = 0; k < this->devices(); ++k)
  {
    DeviceState& d = *this->Devices[k];
    d.handler = umockdev_ioctl_base_new();
    g_signal_connect(d.handler, "handle-ioctl", G_CALLBACK(&DeviceState::onIoctl), &d);
    g_signal_connect(d.handler, "client-connected", G_CALLBACK(&DeviceState::onConnected), &d);
    g_signal_connect(d.handler, "client-vanished", G_CALLBACK(&DeviceState::onVanished), &d);
    this->attach(k);
    const auto& later = this->Options.unpluggedAtStart;
    if (std::find(later.begin(), later.end(), k) != later.end())
    {
      std::lock_guard<std::mutex> lock(d.mutex);
      d.log.unplugged = true;
      continue;
    }
    this->add(k);
  }
  this->Started = true;
}

std::string XBusEmulator::nodePath(int address) const
{
  char node[48];
  std::snprintf(node, sizeof(node), "/dev/bus/usb/%03d/%03d", this->Options.bus, address);
  return node;
}

void XBusEmulator::attach(int k)
{
  DeviceState& d = *this->Devices[k];
  GError* error = nullptr;
  if (!umockdev_testbed_attach_ioctl(this->Testbed, d.devnode.c_str(), d.handler, &error))
  {
    const std::string msg = error ? error->message : "unknown error";
    if (error)
    {
      g_error_free(error);
    }
    throw std::runtime_error(
      "XBusEmulator: cannot attach the ioctl handler to " + d.devnode + ": " + msg);
  }
  d.attached = true;
}

void XBusEmulator::stop()
{
  for (auto& dp : this->Devices)
  {
    DeviceState& d = *dp;
    if (d.attached)
    {
      umockdev_testbed_detach_ioctl(this->Testbed, d.devnode.c_str(), nullptr);
      d.attached = false;
    }
    if (d.handler)
    {
      g_signal_handlers_disconnect_by_data(d.handler, &d);
      g_object_unref(d.handler);
      d.handler = nullptr;
    }
    if (d.present)
    {
      umockdev_testbed_remove_device(this->Testbed, d.sysfs.c_str());
      d.present = false;
    }
    std::lock_guard<std::mutex> lock(d.mutex);
    d.dropUrbs(d.pendingIn, nullptr);
    d.dropUrbs(d.done, nullptr);
  }
  this->Started = false;
}

std::uint32_t XBusEmulator::deviceId(int device) const
{
  return this->Devices.at(device)->id;
}

std::string XBusEmulator::deviceIdHex(int device) const
{
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%08X", this->deviceId(device));
  return buf;
}

int XBusEmulator::address(int device) const
{
  return this->Devices.at(device)->address;
}

std::string XBusEmulator::sysfsPath(int device) const
{
  return this->Devices.at(device)->sysfs;
}

std::string XBusEmulator::description(int device) const
{
  return describeDevice(
    this->Options, device, this->deviceId(device), this->Devices.at(device)->address);
}

void XBusEmulator::unplug(int device)
{
  DeviceState& d = *this->Devices.at(device);
  // Off the bus (its node put back at once, see createNode) before its
  // transfers fail: the driver, which learns of the loss from a failed
  // transfer and then lists the bus, never finds the node missing.
  if (d.present)
  {
    umockdev_testbed_remove_device(this->Testbed, d.sysfs.c_str());
    d.present = false;
    this->createNode(device);
  }
  std::lock_guard<std::mutex> lock(d.mutex);
  d.log.unplugged = true; // from here every request is answered with ENODEV
  d.log.measuring = false;
  d.out.clear();
}

void XBusEmulator::replug(int device, int address)
{
  DeviceState& d = *this->Devices.at(device);
  if (address > 0 && address != d.address)
  {
    if (d.present)
    {
      throw std::logic_error("XBusEmulator: unplug a device before re-plugging it elsewhere");
    }
    if (d.attached)
    {
      umockdev_testbed_detach_ioctl(this->Testbed, d.devnode.c_str(), nullptr);
      d.attached = false;
    }
    d.address = address;
    d.devnode = this->nodePath(address);
    this->attach(device);
  }
  {
    std::lock_guard<std::mutex> lock(d.mutex);
    // Power-on state: configuration mode, counter from 0, nothing queued.
    d.log.unplugged = false;
    d.log.measuring = false;
    d.config.clear();
    d.commandBytes.clear();
    d.out.clear();
    d.nextFrame = 0;
    d.dueBase = 0;
    d.log.hung = false; // a power cycle clears a hang (hangMid stays armed)
  }
  if (!d.present)
  {
    this->add(device);
  }
}

void XBusEmulator::setStalled(int device, bool stalled)
{
  DeviceState& d = *this->Devices.at(device);
  std::lock_guard<std::mutex> lock(d.mutex);
  if (d.stalled && !stalled)
  {
    // Resume without a burst: the clock restarts at the next frame.
    d.t0 = g_get_monotonic_time();
    d.dueBase = d.nextFrame;
  }
  d.stalled = stalled;
}

void XBusEmulator::setSilent(int device, bool silent)
{
  DeviceState& d = *this->Devices.at(device);
  std::lock_guard<std::mutex> lock(d.mutex);
  d.silent = silent;
}

void XBusEmulator::setHangAt(int device, int mid)
{
  DeviceState& d = *this->Devices.at(device);
  std::lock_guard<std::mutex> lock(d.mutex);
  d.hangMid = mid;
}

void XBusEmulator::injectFault(int device, std::uint64_t frameNumber, Fault fault)
{
  DeviceState& d = *this->Devices.at(device);
  std::lock_guard<std::mutex> lock(d.mutex);
  d.faults[frameNumber].push_back(fault);
}

EmulatedDeviceLog XBusEmulator::log(int device) const
{
  const DeviceState& d = *this->Devices.at(device);
  std::lock_guard<std::mutex> lock(d.mutex);
  return d.log;
}

XBusEmulator::Values XBusEmulator::signal(int device, std::uint64_t n, double rate)
{
  // Smooth, distinct per device and axis, and far from float32 edge cases.
  const double t = static_cast<double>(n) / rate;
  const double k = device;
  Values v;
  for (int i = 0; i < 3; ++i)
  {
    v.acc[i] = static_cast<float>(
      (i == 2 ? 9.81 : 0.0) + 2.0 * std::sin(2 * M_PI * (0.7 + 0.1 * i) * t + k));
    v.gyr[i] = static_cast<float>(1.5 * std::cos(2 * M_PI * (0.3 + 0.05 * i) * t + 0.5 * k + i));
    v.mag[i] =
      static_cast<float>(0.4 * std::sin(2 * M_PI * 0.2 * t + 1.3 * i + k) + (i == 0 ? 0.2 : 0.0));
  }
  const double angle = 0.8 * std::sin(2 * M_PI * 0.25 * t + k);
  const double ax[3] = { 0.48, 0.6, 0.64 }; // unit axis
  v.quat[0] = static_cast<float>(std::cos(angle / 2));
  for (int i = 0; i < 3; ++i)
  {
    v.quat[i + 1] = static_cast<float>(std::sin(angle / 2) * ax[i]);
  }
  return v;
}

} // namespace usbemu
} // namespace imu
