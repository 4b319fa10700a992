// SPDX-License-Identifier: BSD-3-Clause
// Delsys Trigno (the hardware of the seed thesis) as a live driver (its protocol
// without sockets: TrignoProtocol.h; a server emulator: Core/src/testing).
//
// The Trigno base station is not read over USB: Delsys' "Trigno Control
// Utility" (TCU, Windows) serves its data over TCP, written here by hand
// (no packaged library speaks it). Public facts used (Delsys' SDK user guide
// as quoted by public clients: axopy/pytrigno, BiRDLab-UMinho/trignoclient,
// louisgevers/delsys-trigno-client, BCI2000's DelsysTrigno module):
// - command port 50040: ASCII commands terminated by CR LF CR LF; every reply
//   is terminated the same way. On connect the server sends a greeting,
//   "Delsys Trigno System Digital Protocol Version 3.6.0" (BCI2000 checks
//   this prefix). START and STOP answer "OK"; QUIT answers "BYE"; an unknown
//   command answers "INVALID COMMAND".
// - queries: "SENSOR n PAIRED?" (YES / NO, n = 1..16), "SENSOR n TYPE?" (one
//   letter), "FRAME INTERVAL?" (seconds, 0.0135 on a legacy system) and
//   "MAX SAMPLES AUX?" (auxiliary samples per frame, 2), so the auxiliary rate
//   is 2 / 0.0135 = 148.148 Hz ("about 148.1 Hz", pytrigno);
//   "ENDIAN BIG" / "ENDIAN LITTLE" set the byte order of the data ports;
//   "BACKWARDS COMPATIBILITY ON" and "UPSAMPLE OFF" keep the legacy layout of
//   the data ports on newer (Avanti) systems.
// - data ports: IEEE float32 values, little-endian by default (pytrigno reads
//   them with struct '<f'), one frame after another with no header, counter or
//   checksum; "always process bytes in multiples of (channels on the port) x
//   4 bytes" (SDK guide). EMG port 50041: 16 floats per frame (V). Auxiliary
//   port 50042: 16 sensors x 3 floats (accelerometer x, y, z in g, pytrigno).
//   Trigno IM and Avanti sensors stream their inertial data on the IM auxiliary
//   port 50044 (IM EMG on 50043): 9 floats per sensor, 16 x 9 = 144 per frame
//   (pytrigno's TrignoIMU reads 9 channels per sensor there); in each sensor's
//   block accelerometer x, y, z (g), gyroscope x, y, z (deg/s), magnetometer x, y,
//   z (uT), the order and units of the SDK user guide's IM channel list as client
//   code quotes it. TrignoOptions::layout chooses the port the driver reads; the
//   handshake is the same (the legacy layout pinned on the legacy ports).
// Decided here where the facts stop: the driver sends ENDIAN LITTLE and
// requires OK; it tolerates an "INVALID" answer to BACKWARDS COMPATIBILITY /
// UPSAMPLE (servers older than those commands are always legacy) and to
// FRAME INTERVAL? / MAX SAMPLES AUX? (then the legacy 2 / 13.5 ms is assumed),
// each reported as Event::Info; any other unexpected answer is a DriverError
// naming the command and the answer.
// Trigno frames carry no counter: the driver numbers frames consecutively on
// a connection (TCP loses nothing), and after a reconnection it advances the
// frame number by the frames the elapsed host time accounts for, so the time
// the station was away is a counted gap (missing cells), never invented data.
#ifndef imu_Trigno_h
#define imu_Trigno_h

#include "imu/live/Live.h"
#include "imu/live/trigno/TrignoProtocol.h"

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace imu
{
namespace live
{

struct TrignoOptions
{
  std::string host = "127.0.0.1";
  int commandPort = 50040;
  /// What the auxiliary port carries: the legacy accelerometer port (50042, the
  /// default here) or the IM port of Trigno IM and Avanti sensors (50044: acc, gyro, mag).
  TrignoAuxLayout layout = TrignoAuxLayout::Accelerometer;
  /// The auxiliary port read; 0: the layout's SDK default (50042 or 50044).
  int auxPort = 50042;
  /// EMG port; 0 (default) leaves it unconnected. When set, its frames are
  /// read and discarded (the data contract has no EMG signal yet) so that the
  /// server never blocks on a full socket.
  int emgPort = 0;
  /// Sensor slots to stream (1..16); empty: every slot the server reports paired.
  std::vector<int> sensors;
  /// "id=point" entries separated by commas or semicolons, id being "trignoN"
  /// or "N"; unmapped sensors take the thesis's 16 points by order, else the id.
  std::string mapping;
  double connectTimeout = 2.0;    ///< s, per TCP connection attempt
  double replyTimeout = 2.0;      ///< s, for the greeting and each command reply
  double stallTimeout = 1.0;      ///< s without a byte on the aux port: Event::Timeout
  double reconnectInterval = 0.5; ///< s between reconnection attempts
};

/// Live driver for a Delsys Trigno system through its TCP server.
/// One device per active sensor slot (id "trignoN"); each auxiliary frame
/// gives one Sample per device: acceleration in m/s^2 (g x 9.80665), in the IMU
/// layout also the rate of turn (rad/s) and the magnetic field (uT), counter =
/// frame number. Disconnection: Event::DeviceLost (device -1, the whole
/// station) then reconnection attempts every reconnectInterval until stop();
/// back: Event::DeviceRejoined (device -1). No byte for stallTimeout:
/// Event::Timeout (once per stall). Every wait is bounded (poll with timeouts,
/// a wake pipe for stop()).
class TrignoDriver : public Driver
{
public:
  explicit TrignoDriver(TrignoOptions options = TrignoOptions());
  ~TrignoDriver() override;
  TrignoDriver(const TrignoDriver&) = delete;
  TrignoDriver& operator=(const TrignoDriver&) = delete;

  std::string name() const override { return "Delsys Trigno"; }
  void start(Sink& sink) override;
  void stop() override;
  bool running() const override;
  std::vector<DeviceInfo> devices() const override;
  double rate() const override;
  DriverStats stats() const override;

  const TrignoOptions& options() const { return this->Options; }
  /// Sensor slot (1..16) of each device, in device order.
  std::vector<int> sensorSlots() const;
  /// The server's greeting line (without the terminator).
  std::string greeting() const;
  /// Successful reconnections since start().
  std::uint64_t reconnections() const { return this->Reconnections.load(); }
  /// "host:port" as used in messages.
  std::string endpoint(int port) const;

private:
  struct Connection;
  void handshake(Connection& c, bool first);
  void worker();
  bool streamUntilLost(Connection& c);
  bool sleepInterruptible(double seconds);
  void emit(Event::Kind kind, const std::string& message);
  void closeAll(Connection& c);

  TrignoOptions Options;
  Sink* TheSink = nullptr;
  mutable std::mutex Mutex; ///< guards Devices, Slots, Greeting, Rate
  std::mutex StartStop;     ///< serialises start() and stop()
  std::vector<DeviceInfo> Devices;
  std::vector<int> Slots;
  std::string Greeting;
  double Rate = 0.0;
  std::unique_ptr<Connection> Conn;
  std::thread Worker;
  std::atomic<bool> Running{ false };
  std::atomic<bool> StopRequested{ false };
  int WakePipe[2] = { -1, -1 };
  std::atomic<std::uint64_t> Samples{ 0 }, PacketErrors{ 0 }, CounterGaps{ 0 }, Timeouts{ 0 },
    DeviceLosses{ 0 }, Reconnections{ 0 };
  /// The aux stream's decoder (frame numbers across reconnections); made by
  /// start() after the first handshake, then used by the worker only.
  std::unique_ptr<TrignoAuxDecoder> Aux;
};

} // namespace live
} // namespace imu

#endif
