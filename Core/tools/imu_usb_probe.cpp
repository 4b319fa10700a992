// SPDX-License-Identifier: BSD-3-Clause
// imu_usb_probe: lists the Xsens MTi devices on the USB bus and streams from
// them for a few seconds, printing what arrived.
//   imu_usb_probe [seconds=3] [rate=100]
// Exit code 0 when every device streamed, 1 on an error, 2 when no device.
#include "imu/live/usb/UsbXBus.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

namespace
{

class PrintingSink : public imu::live::Sink
{
public:
  void onSample(const imu::live::Sample& s) override
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    if (s.device >= static_cast<int>(this->Counts.size()))
    {
      this->Counts.resize(static_cast<std::size_t>(s.device) + 1, 0);
    }
    ++this->Counts[static_cast<std::size_t>(s.device)];
  }
  void onEvent(const imu::live::Event& e) override
  {
    std::printf(
      "event %s (device %d): %s\n", imu::live::eventKindName(e.kind), e.device, e.message.c_str());
  }
  std::vector<unsigned long> counts()
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    return this->Counts;
  }

private:
  std::mutex Mutex;
  std::vector<unsigned long> Counts;
};

} // namespace

int main(int argc, char** argv)
{
  const double seconds = argc > 1 ? std::atof(argv[1]) : 3.0;
  const double rate = argc > 2 ? std::atof(argv[2]) : 100.0;
  try
  {
    const auto list = imu::live::listUsbXBusDevices();
    std::printf("%zu matching device(s)\n", list.size());
    for (const auto& l : list)
    {
      std::printf("  bus %03d address %03d  %04x:%04x\n", l.bus, l.address, l.vendor, l.product);
    }
    if (list.empty())
    {
      return 2;
    }
    imu::live::UsbXBusOptions options;
    options.rate = rate;
    imu::live::UsbXBusDriver driver(options);
    PrintingSink sink;
    driver.start(sink);
    for (const auto& d : driver.devices())
    {
      std::printf("  device %s (%s) -> %s\n", d.id.c_str(), d.product.c_str(), d.point.c_str());
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    driver.stop();
    const auto counts = sink.counts();
    const auto stats = driver.deviceStats();
    bool allStreamed = true;
    for (std::size_t i = 0; i < stats.size(); ++i)
    {
      const unsigned long n = i < counts.size() ? counts[i] : 0;
      allStreamed = allStreamed && n > 0;
      std::printf("device %zu: %lu samples in %.1f s (%.1f Hz), %llu bytes, %llu counter gaps, "
                  "%llu packet errors, %llu timeouts, %llu losses\n",
        i, n, seconds, seconds > 0 ? n / seconds : 0.0,
        static_cast<unsigned long long>(stats[i].bytes),
        static_cast<unsigned long long>(stats[i].counterGaps),
        static_cast<unsigned long long>(stats[i].parser.errors() + stats[i].deviceErrors),
        static_cast<unsigned long long>(stats[i].timeouts),
        static_cast<unsigned long long>(stats[i].losses));
    }
    return allStreamed ? 0 : 1;
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "imu_usb_probe: %s\n", e.what());
    return 1;
  }
}
