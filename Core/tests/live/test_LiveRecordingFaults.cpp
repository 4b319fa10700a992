// SPDX-License-Identifier: BSD-3-Clause
// The live recording under a full disk or the file-size limit (issue #11):
// the session keeps streaming, reports the fault once (Event RecordingFault)
// and its end (RecordingResumed), motion.tsv stays a file imu::bids::read
// opens with every row before the fault (never half a line), the rows in
// between are written late in order or, beyond the hold, become n/a rows
// (counted), and the file's row k is always session sample k.
//
// The file-size limit (RLIMIT_FSIZE) is set in a forked child, which would be
// killed by SIGXFSZ if the recorder let the signal through: the parent checks
// that the child exited normally, then reads what it left on disk and the
// report it wrote to a pipe (the child does no gtest assertions of its own).
// A full disk is a small tmpfs mounted for the test (root only; skipped
// otherwise). Expected values are the ones the test itself sent.
#include "imu/live/LiveDrivers.h"
#include "imu/live/LiveSession.h"
#include "imu/io/MotionBIDS.h"
#include "imu/live/xbus/XBusCapture.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <thread>

#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace
{
using namespace imu;
using namespace imu::live;
namespace fs = std::filesystem;

constexpr double Rate = 100.0;
constexpr double T0 = 500.0; // host time of the first sample

/// Two devices "p0", "p1" at 100 Hz, driven by the test: sample k of device d
/// carries counter k, acc = (d, k, 1), gyr = (k / 10, 0, -d), no magnetometer.
class HandDriver : public Driver
{
public:
  std::string name() const override { return "Hand"; }
  void start(Sink& sink) override
  {
    this->TheSink = &sink;
    this->Running = true;
  }
  void stop() override { this->Running = false; }
  bool running() const override { return this->Running; }
  std::vector<DeviceInfo> devices() const override
  {
    return { DeviceInfo{ "h0", "p0", "hand" }, DeviceInfo{ "h1", "p1", "hand" } };
  }
  double rate() const override { return Rate; }
  DriverStats stats() const override { return DriverStats(); }
  /// Sample k of both devices, arriving at T0 + later + k / Rate.
  void push(std::uint32_t k, double later = 0.0)
  {
    for (int d = 0; d < 2; ++d)
    {
      Sample s;
      s.device = d;
      s.hostTime = T0 + later + k / Rate;
      s.hasCounter = true;
      s.counter = k % 65536;
      s.hasAcc = s.hasGyr = true;
      s.acc = { { static_cast<double>(d), static_cast<double>(k), 1.0 } };
      s.gyr = { { k / 10.0, 0.0, -static_cast<double>(d) } };
      this->TheSink->onSample(s);
    }
  }

  void event(Event::Kind kind, int device)
  {
    Event e;
    e.kind = kind;
    e.device = device;
    e.message = "by hand";
    this->TheSink->onEvent(e);
  }

private:
  Sink* TheSink = nullptr;
  bool Running = false;
};

/// A session fed by hand, row by row, its events collected.
struct Feeder
{
  explicit Feeder(const SessionOptions& o)
    : Session(o)
  {
    auto d = std::make_unique<HandDriver>();
    this->Drv = d.get();
    this->Session.start(std::move(d));
  }
  /// Pushes n rows, polling every 20 rows (and giving the recorder a moment).
  void rows(std::uint32_t n)
  {
    for (std::uint32_t i = 0; i < n; ++i)
    {
      this->Drv->push(this->Next++);
      if (this->Next % 20 == 0)
      {
        this->poll();
        std::this_thread::sleep_for(std::chrono::milliseconds(this->PauseMs));
      }
    }
  }
  void poll()
  {
    this->Session.poll();
    for (auto& e : this->Session.takeEvents())
    {
      this->Events.push_back(e);
    }
  }
  std::size_t count(Event::Kind kind) const
  {
    std::size_t n = 0;
    for (const auto& e : this->Events)
    {
      n += e.kind == kind;
    }
    return n;
  }
  /// Streams until an event of `kind` has come (true) or 20 s passed.
  bool until(Event::Kind kind)
  {
    const std::size_t before = this->count(kind);
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (this->count(kind) == before)
    {
      if (std::chrono::steady_clock::now() > end)
      {
        return false;
      }
      this->rows(20);
    }
    return true;
  }
  std::string message(Event::Kind kind, std::size_t which = 0) const
  {
    for (const auto& e : this->Events)
    {
      if (e.kind == kind && which-- == 0)
      {
        return e.message;
      }
    }
    return std::string();
  }
  void stop()
  {
    this->Session.stop();
    for (auto& e : this->Session.takeEvents())
    {
      this->Events.push_back(e);
    }
  }

  LiveSession Session;
  HandDriver* Drv = nullptr;
  std::uint32_t Next = 0;
  int PauseMs = 1; ///< after every 20 rows (1 ms: 20,000 rows/s)
  std::vector<Event> Events;
};

enum class RowKind
{
  Values, ///< exactly what the HandDriver sent for that row
  NA,     ///< every value cell n/a
  Bad
};

/// What row r of a recording made by a Feeder holds.
RowKind rowKind(const SignalTable& t, std::size_t r)
{
  bool allNaN = true, exact = true;
  for (int d = 0; d < 2; ++d)
  {
    const Signal* acc = t.find("p" + std::to_string(d) + "_ACCEL");
    const Signal* gyr = t.find("p" + std::to_string(d) + "_GYRO");
    if (!acc || !gyr)
    {
      return RowKind::Bad;
    }
    const double k = static_cast<double>(r);
    const double want[6] = { static_cast<double>(d), k, 1.0, k / 10.0, 0.0,
      -static_cast<double>(d) };
    for (int c = 0; c < 3; ++c)
    {
      const double got[2] = { acc->at(r, c), gyr->at(r, c) };
      for (int g = 0; g < 2; ++g)
      {
        allNaN = allNaN && std::isnan(got[g]);
        exact = exact && got[g] == want[3 * g + c];
      }
    }
  }
  return exact ? RowKind::Values : allNaN ? RowKind::NA : RowKind::Bad;
}

/// Rows of the recording: how many hold values, how many are n/a, how many
/// are neither; the n/a rows' first index and whether they are one run;
/// whether time = index / rate everywhere.
struct Census
{
  std::size_t rows = 0, values = 0, na = 0, bad = 0;
  std::int64_t firstNA = -1, lastNA = -1;
  bool timeOk = true;
};

Census census(const SignalTable& t)
{
  Census c;
  c.rows = t.rows();
  for (std::size_t r = 0; r < t.rows(); ++r)
  {
    c.timeOk = c.timeOk && t.time[r] == static_cast<double>(r) / Rate;
    switch (rowKind(t, r))
    {
      case RowKind::Values:
        ++c.values;
        break;
      case RowKind::NA:
        ++c.na;
        c.firstNA = c.firstNA < 0 ? static_cast<std::int64_t>(r) : c.firstNA;
        c.lastNA = static_cast<std::int64_t>(r);
        break;
      case RowKind::Bad:
        ++c.bad;
        break;
    }
  }
  return c;
}

std::string tempDir(const std::string& name)
{
  const auto dir =
    fs::temp_directory_path() / ("imu_recfault_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

SessionOptions recordingOptions(const std::string& dir)
{
  SessionOptions o;
  o.recordingDirectory = dir;
  o.flushInterval = 0.01; // the recorder writes (and retries) every 10 ms
  o.windowLength = 2.0;
  return o;
}

std::string motionPathIn(const std::string& dir)
{
  return dir + "/sub-01/motion/sub-01_task-live_tracksys-imu_run-1_motion.tsv";
}

/// The child's report: "key value" lines.
using Report = std::map<std::string, std::string>;

struct ChildResult
{
  int status = 0;
  Report report;
  std::string text;
};

/// Runs `body` in a forked child with RLIMIT_FSIZE's soft limit at `limit`
/// bytes (the hard limit unchanged, so the child can raise it again) and
/// returns its wait status and report. The child exits 0 after the body, 2
/// on an exception; a SIGXFSZ that got through would kill it instead.
ChildResult inChild(rlim_t limit, const std::function<void(std::ostream&)>& body)
{
  int p[2];
  if (::pipe(p) != 0)
  {
    ADD_FAILURE() << "pipe: " << std::strerror(errno);
    return ChildResult();
  }
  const pid_t pid = ::fork();
  if (pid == 0)
  {
    ::close(p[0]);
    std::ostringstream os;
    int code = 0;
    try
    {
      rlimit r{};
      ::getrlimit(RLIMIT_FSIZE, &r);
      r.rlim_cur = limit;
      if (::setrlimit(RLIMIT_FSIZE, &r) != 0)
      {
        throw std::runtime_error(std::string("setrlimit: ") + std::strerror(errno));
      }
      body(os);
    }
    catch (const std::exception& ex)
    {
      os << "exception " << ex.what() << "\n";
      code = 2;
    }
    const std::string s = os.str();
    std::size_t off = 0;
    while (off < s.size())
    {
      const ssize_t w = ::write(p[1], s.data() + off, s.size() - off);
      if (w <= 0)
      {
        break;
      }
      off += static_cast<std::size_t>(w);
    }
    ::close(p[1]);
    ::_exit(code);
  }
  ::close(p[1]);
  ChildResult res;
  char buf[4096];
  for (ssize_t n; (n = ::read(p[0], buf, sizeof(buf))) > 0;)
  {
    res.text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(p[0]);
  ::waitpid(pid, &res.status, 0);
  std::istringstream in(res.text);
  for (std::string line; std::getline(in, line);)
  {
    const auto sp = line.find(' ');
    res.report[line.substr(0, sp)] = sp == std::string::npos ? std::string() : line.substr(sp + 1);
  }
  return res;
}

/// Back to the hard limit: the file-size limit's "space returns".
void raiseFileSizeLimit()
{
  rlimit r{};
  ::getrlimit(RLIMIT_FSIZE, &r);
  r.rlim_cur = r.rlim_max;
  if (::setrlimit(RLIMIT_FSIZE, &r) != 0)
  {
    throw std::runtime_error(std::string("setrlimit: ") + std::strerror(errno));
  }
}

/// The recording as it is on disk now (in the child, mid-fault).
void snapshot(std::ostream& os, const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  os << "snapshotSize " << bytes.size() << "\n";
  os << "snapshotEndsWithNewline " << (!bytes.empty() && bytes.back() == '\n') << "\n";
  try
  {
    const Census c = census(bids::read(path));
    os << "snapshotRows " << c.rows << "\nsnapshotValues " << c.values << "\nsnapshotTimeOk "
       << c.timeOk << "\n";
  }
  catch (const std::exception& ex)
  {
    os << "snapshotError " << ex.what() << "\n";
  }
}

std::uint64_t num(const Report& r, const std::string& key)
{
  const auto it = r.find(key);
  return it == r.end() ? ~std::uint64_t(0) : std::stoull(it->second);
}

bool exitedCleanly(const ChildResult& c)
{
  return WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0;
}

std::string describe(const ChildResult& c)
{
  std::ostringstream os;
  if (WIFSIGNALED(c.status))
  {
    os << "the child was killed by signal " << WTERMSIG(c.status) << " ("
       << strsignal(WTERMSIG(c.status)) << ")";
  }
  else
  {
    os << "the child exited " << WEXITSTATUS(c.status);
  }
  os << "; its report:\n" << c.text;
  return os.str();
}

void reportSession(std::ostream& os, Feeder& f)
{
  const SessionStats st = f.Session.stats();
  os << "sessionRows " << f.Session.sessionSamples() << "\n";
  os << "rowsRecorded " << st.rowsRecorded << "\nrowsNotRecorded " << st.rowsNotRecorded << "\n";
  os << "recordingFaults " << st.recordingFaults << "\n";
  os << "faultEvents " << f.count(Event::Kind::RecordingFault) << "\n";
  os << "resumedEvents " << f.count(Event::Kind::RecordingResumed) << "\n";
  os << "errorEvents " << f.count(Event::Kind::Error) << "\n";
  os << "fault0 " << f.message(Event::Kind::RecordingFault, 0) << "\n";
  os << "fault1 " << f.message(Event::Kind::RecordingFault, 1) << "\n";
  os << "resumed0 " << f.message(Event::Kind::RecordingResumed, 0) << "\n";
  os << "streaming " << f.Session.streaming() << "\n";
}

/// The sidecar with the project's metadata file beside it merged in (what a reader sees).
nlohmann::json sidecar(const std::string& motionPath)
{
  std::ifstream js(motionPath.substr(0, motionPath.size() - 4) + ".json");
  nlohmann::json j = nlohmann::json::parse(js, nullptr, false);
  std::ifstream xs(bids::projectMetadataPath(motionPath));
  const nlohmann::json x = nlohmann::json::parse(xs, nullptr, false);
  if (j.is_object() && x.is_object())
  {
    for (auto it = x.begin(); it != x.end(); ++it)
    {
      j.emplace(it.key(), it.value());
    }
  }
  return j;
}

} // namespace

// The file-size limit is reached mid-session: the process lives on (SIGXFSZ
// does not kill it), the fault is reported once, the file then holds every
// row up to the limit's byte, streaming goes on, and when the limit is
// raised the held rows are written late, in order: the finished file holds
// every row of the session with its values, nothing n/a.
TEST(LiveRecordingFaults, FileSizeLimitPausesThenEveryRowIsWrittenInOrder)
{
  const std::string dir = tempDir("fsize");
  const rlim_t limit = 48 * 1024;
  const ChildResult c = inChild(limit,
    [&](std::ostream& os)
    {
      Feeder f(recordingOptions(dir));
      if (!f.until(Event::Kind::RecordingFault))
      {
        throw std::runtime_error("no RecordingFault event");
      }
      os << "rowsAtFault " << f.Session.sessionSamples() << "\n";
      // Let the recorder settle on the fault (it retries every 10 ms), then
      // look at the file while the stream goes on.
      f.rows(400);
      snapshot(os, f.Session.motionPath());
      os << "heldDuringFault " << f.Session.stats().rowsHeld << "\n";
      os << "streamingDuringFault " << f.Session.streaming() << "\n";
      raiseFileSizeLimit();
      if (!f.until(Event::Kind::RecordingResumed))
      {
        throw std::runtime_error("no RecordingResumed event");
      }
      f.rows(200);
      f.stop();
      reportSession(os, f);
    });
  ASSERT_TRUE(exitedCleanly(c)) << describe(c);
  const Report& r = c.report;
  // Mid-fault: a readable file, every row with its values, up to the limit.
  EXPECT_EQ(num(r, "snapshotEndsWithNewline"), 1u) << c.text;
  EXPECT_LE(num(r, "snapshotSize"), static_cast<std::uint64_t>(limit));
  EXPECT_LT(static_cast<std::uint64_t>(limit) - num(r, "snapshotSize"), 80u)
    << "the file should be filled with whole lines up to the limit (a line is < 80 bytes here)";
  EXPECT_EQ(num(r, "snapshotValues"), num(r, "snapshotRows")) << c.text;
  EXPECT_EQ(num(r, "snapshotTimeOk"), 1u);
  EXPECT_GT(num(r, "snapshotRows"), 500u);
  EXPECT_GT(num(r, "heldDuringFault"), 0u);
  EXPECT_EQ(num(r, "streamingDuringFault"), 1u);
  // Reported once each; the message names the cause.
  EXPECT_EQ(num(r, "faultEvents"), 1u) << c.text;
  EXPECT_EQ(num(r, "resumedEvents"), 1u) << c.text;
  EXPECT_EQ(num(r, "errorEvents"), 0u)
    << "a recording fault must not be an Error (that stops the stream)";
  EXPECT_EQ(num(r, "recordingFaults"), 1u);
  EXPECT_NE(r.at("fault0").find("File too large"), std::string::npos) << r.at("fault0");
  EXPECT_NE(r.at("fault0").find("RLIMIT_FSIZE"), std::string::npos) << r.at("fault0");
  EXPECT_NE(r.at("fault0").find("recording paused at t = "), std::string::npos) << r.at("fault0");
  EXPECT_NE(r.at("resumed0").find(" 0 rows could not be held"), std::string::npos)
    << r.at("resumed0");
  // The finished file: every row of the session, in order, with its values.
  const std::uint64_t rows = num(r, "sessionRows");
  EXPECT_EQ(num(r, "rowsRecorded"), rows);
  EXPECT_EQ(num(r, "rowsNotRecorded"), 0u);
  const std::string path = motionPathIn(dir);
  const Census cs = census(bids::read(path));
  EXPECT_EQ(cs.rows, rows);
  EXPECT_EQ(cs.values, rows);
  EXPECT_EQ(cs.bad, 0u);
  EXPECT_TRUE(cs.timeOk);
  const auto j = sidecar(path);
  ASSERT_TRUE(j.is_object());
  EXPECT_DOUBLE_EQ(j.at("RecordingDuration").get<double>(), static_cast<double>(rows) / Rate);
  EXPECT_EQ(j.at("LiveRowsRecorded").get<std::uint64_t>(), rows);
  EXPECT_EQ(j.at("LiveRowsNotRecorded").get<std::uint64_t>(), 0u);
  fs::remove_all(dir);
}

// Longer than the hold: the rows that could not be held are counted, and the
// file gets one n/a row for each, in their place, so the time base stays
// uniform and nothing is silently skipped.
TEST(LiveRecordingFaults, RowsBeyondTheHoldBecomeNaRowsInTheirPlace)
{
  const std::string dir = tempDir("hold");
  const ChildResult c = inChild(32 * 1024,
    [&](std::ostream& os)
    {
      SessionOptions o = recordingOptions(dir);
      o.recordingHoldBytes = 1; // the minimum: 1000 rows
      Feeder f(o);
      if (!f.until(Event::Kind::RecordingFault))
      {
        throw std::runtime_error("no RecordingFault event");
      }
      f.rows(3000); // 1000 held, the rest beyond the hold
      os << "notRecordedDuringFault " << f.Session.stats().rowsNotRecorded << "\n";
      os << "heldDuringFault " << f.Session.stats().rowsHeld << "\n";
      raiseFileSizeLimit();
      // From here 1,000 rows/s: the 1,000-row hold covers a recorder thread
      // kept off the cores for up to 1 s by a busy machine.
      f.PauseMs = 20;
      if (!f.until(Event::Kind::RecordingResumed))
      {
        throw std::runtime_error("no RecordingResumed event");
      }
      os << "notRecordedAtResume " << f.Session.stats().rowsNotRecorded << "\n";
      f.rows(300);
      f.stop();
      reportSession(os, f);
    });
  ASSERT_TRUE(exitedCleanly(c)) << describe(c);
  const Report& r = c.report;
  EXPECT_EQ(num(r, "heldDuringFault"), 1000u) << c.text;
  const std::uint64_t lost = num(r, "rowsNotRecorded");
  EXPECT_GE(lost, 1900u) << c.text;
  // (Rows pushed after the limit was raised but before the recorder's next
  // attempt still found the hold full: counted too, in the same run.)
  EXPECT_GE(lost, num(r, "notRecordedDuringFault"));
  EXPECT_EQ(num(r, "faultEvents"), 1u);
  EXPECT_EQ(num(r, "resumedEvents"), 1u);
  EXPECT_EQ(num(r, "notRecordedAtResume"), lost) << "nothing lost after the resume";
  EXPECT_NE(
    r.at("resumed0").find(" " + std::to_string(lost) + " rows could not be held and are n/a rows"),
    std::string::npos)
    << r.at("resumed0");
  const std::uint64_t rows = num(r, "sessionRows");
  EXPECT_EQ(num(r, "rowsRecorded") + lost, rows);
  const std::string path = motionPathIn(dir);
  const SignalTable rec = bids::read(path);
  const Census cs = census(rec);
  EXPECT_EQ(cs.rows, rows) << "one file row per session row";
  EXPECT_EQ(cs.bad, 0u);
  EXPECT_EQ(cs.na, lost);
  EXPECT_EQ(cs.values + cs.na, rows);
  // The lost rows are one stretch; a few rows that arrived while the hold
  // was being written back found room and are in place among them.
  EXPECT_GE(cs.lastNA - cs.firstNA + 1, static_cast<std::int64_t>(lost));
  EXPECT_LE(cs.lastNA - cs.firstNA + 1, static_cast<std::int64_t>(lost) + 50);
  EXPECT_TRUE(cs.timeOk) << "time = index / rate on the n/a rows too";
  // The reader counts the n/a cells, per channel.
  const auto it = rec.missingPerChannel.find("p0_ACCEL_x");
  ASSERT_NE(it, rec.missingPerChannel.end());
  EXPECT_EQ(static_cast<std::uint64_t>(it->second), lost);
  const auto j = sidecar(path);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("LiveRowsNotRecorded").get<std::uint64_t>(), lost);
  EXPECT_EQ(j.at("LiveRowsRecorded").get<std::uint64_t>(), rows - lost);
  fs::remove_all(dir);
}

// Still at the limit when streaming stops: the file holds every row before
// the fault (whole lines, readable), the rest is counted and reported once
// more at stop, and the sidecar (small, under the limit) is completed.
TEST(LiveRecordingFaults, LimitStillReachedAtStopKeepsEveryRowBeforeTheFault)
{
  const std::string dir = tempDir("stopfull");
  const rlim_t limit = 24 * 1024;
  const ChildResult c = inChild(limit,
    [&](std::ostream& os)
    {
      Feeder f(recordingOptions(dir));
      if (!f.until(Event::Kind::RecordingFault))
      {
        throw std::runtime_error("no RecordingFault event");
      }
      f.rows(300);
      f.stop();
      reportSession(os, f);
    });
  ASSERT_TRUE(exitedCleanly(c)) << describe(c);
  const Report& r = c.report;
  const std::uint64_t rows = num(r, "sessionRows");
  const std::string path = motionPathIn(dir);
  ASSERT_LE(fs::file_size(path), static_cast<std::uintmax_t>(limit));
  const Census cs = census(bids::read(path));
  EXPECT_GT(cs.rows, 200u);
  EXPECT_LT(cs.rows, rows);
  EXPECT_EQ(cs.values, cs.rows) << "every row in the file has its values";
  EXPECT_TRUE(cs.timeOk);
  EXPECT_EQ(num(r, "rowsRecorded"), cs.rows);
  EXPECT_EQ(num(r, "rowsNotRecorded"), rows - cs.rows);
  EXPECT_EQ(num(r, "faultEvents"), 2u) << "the fault, then the incomplete recording at stop";
  EXPECT_EQ(num(r, "resumedEvents"), 0u);
  EXPECT_NE(r.at("fault1").find("recording incomplete"), std::string::npos) << r.at("fault1");
  EXPECT_NE(
    r.at("fault1").find("the last " + std::to_string(rows - cs.rows) + " rows"), std::string::npos)
    << r.at("fault1");
  const auto j = sidecar(path);
  ASSERT_TRUE(j.is_object());
  EXPECT_DOUBLE_EQ(j.at("RecordingDuration").get<double>(), static_cast<double>(cs.rows) / Rate);
  EXPECT_EQ(j.at("LiveRowsNotRecorded").get<std::uint64_t>(), rows - cs.rows);
  fs::remove_all(dir);
}

// The limit is below even the dataset's first files: no half dataset is left
// while it lasts, and the dataset is created (with every row) once it is raised.
TEST(LiveRecordingFaults, FaultBeforeTheFirstRowCreatesTheDatasetLater)
{
  const std::string dir = tempDir("first");
  const ChildResult c = inChild(200,
    [&](std::ostream& os)
    {
      Feeder f(recordingOptions(dir));
      if (!f.until(Event::Kind::RecordingFault))
      {
        throw std::runtime_error("no RecordingFault event");
      }
      f.rows(100);
      const std::string path = f.Session.motionPath();
      os << "motionExistsDuringFault " << fs::exists(path) << "\n";
      os << "channelsExistDuringFault "
         << fs::exists(
              path.substr(0, path.size() - std::string("_motion.tsv").size()) + "_channels.tsv")
         << "\n";
      raiseFileSizeLimit();
      if (!f.until(Event::Kind::RecordingResumed))
      {
        throw std::runtime_error("no RecordingResumed event");
      }
      f.stop();
      reportSession(os, f);
    });
  ASSERT_TRUE(exitedCleanly(c)) << describe(c);
  const Report& r = c.report;
  EXPECT_EQ(num(r, "motionExistsDuringFault"), 0u) << c.text;
  EXPECT_EQ(num(r, "channelsExistDuringFault"), 0u) << c.text;
  EXPECT_NE(r.at("fault0").find("cannot create the recording"), std::string::npos)
    << r.at("fault0");
  EXPECT_NE(r.at("fault0").find("File too large"), std::string::npos) << r.at("fault0");
  const std::uint64_t rows = num(r, "sessionRows");
  const Census cs = census(bids::read(motionPathIn(dir)));
  EXPECT_EQ(cs.rows, rows);
  EXPECT_EQ(cs.values, rows);
  EXPECT_TRUE(cs.timeOk);
  EXPECT_TRUE(fs::exists(dir + "/dataset_description.json"));
  fs::remove_all(dir);
}

namespace
{
/// A tmpfs of `bytes` mounted at `dir` for the scope (unmounted, lazily if
/// busy, at the end).
class SmallDisk
{
public:
  SmallDisk(const std::string& dir, std::size_t bytes)
    : Dir(dir)
  {
    const std::string opts = "size=" + std::to_string(bytes) + ",mode=0755";
    if (::mount("imu_small_disk", dir.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, opts.c_str()) == 0)
    {
      this->Mounted = true;
    }
    else
    {
      this->Why = std::strerror(errno);
    }
  }
  ~SmallDisk()
  {
    if (this->Mounted && ::umount2(this->Dir.c_str(), 0) != 0)
    {
      ::umount2(this->Dir.c_str(), MNT_DETACH);
    }
  }
  bool mounted() const { return this->Mounted; }
  const std::string& why() const { return this->Why; }

private:
  std::string Dir;
  bool Mounted = false;
  std::string Why;
};
} // namespace

// A real full disk (ENOSPC) on a 1 MiB tmpfs: paused with the cause named,
// the file readable with every row up to the last byte the disk took;
// deleting a ballast file gives the space back and the held rows follow. The
// ballast (640 KiB) is more than the recording took before the fault: the rows
// fed at 20,000 a second while a loaded machine's recorder catches up fit in
// the space that returns (with a 96 KiB ballast the disk filled again).
TEST(LiveRecordingFaults, FullDiskPausesAndResumesWhenSpaceReturns)
{
  const std::string dir = tempDir("tmpfs");
  {
    SmallDisk disk(dir, 1024 * 1024);
    if (!disk.mounted())
    {
      GTEST_SKIP() << "cannot mount a tmpfs here (" << disk.why()
                   << "; needs root or CAP_SYS_ADMIN): the file-size limit tests cover the rest";
    }
    const std::string ballast = dir + "/ballast";
    {
      std::ofstream b(ballast, std::ios::binary);
      const std::string block(4096, 'x');
      for (int i = 0; i < 160; ++i)
      {
        b << block;
      }
      ASSERT_TRUE(b.good());
    }
    Feeder f(recordingOptions(dir));
    ASSERT_TRUE(f.until(Event::Kind::RecordingFault)) << "the disk never filled";
    f.rows(300);
    EXPECT_TRUE(f.Session.streaming());
    const std::string fault = f.message(Event::Kind::RecordingFault);
    EXPECT_NE(fault.find("No space left on device"), std::string::npos) << fault;
    const std::string path = f.Session.motionPath();
    {
      const Census mid = census(bids::read(path));
      EXPECT_GT(mid.rows, 1000u);
      EXPECT_EQ(mid.values, mid.rows);
      EXPECT_TRUE(mid.timeOk);
    }
    // Read while the recorder keeps retrying (every 10 ms): never half a line.
    for (int i = 0; i < 30; ++i)
    {
      f.rows(20);
      SignalTable again;
      ASSERT_NO_THROW(again = bids::read(path)) << "read " << i << " during the fault";
      EXPECT_EQ(census(again).bad, 0u);
    }
    fs::remove(ballast); // space returns
    ASSERT_TRUE(f.until(Event::Kind::RecordingResumed)) << "the recording did not resume";
    f.rows(100);
    f.stop();
    const SessionStats st = f.Session.stats();
    EXPECT_EQ(f.count(Event::Kind::RecordingFault), 1u);
    EXPECT_EQ(st.rowsNotRecorded, 0u);
    const Census cs = census(bids::read(path));
    EXPECT_EQ(cs.rows, static_cast<std::size_t>(f.Session.sessionSamples()));
    EXPECT_EQ(cs.values, cs.rows);
    EXPECT_EQ(st.rowsRecorded, cs.rows);
  }
  fs::remove_all(dir);
}

// The raw capture beside the recording hits the limit too: its writes run on
// the consumer thread with SIGXFSZ blocked (the child survives), its fault is
// reported once, its file is cut back to whole records and still decodes to
// what was sent; the Motion-BIDS recording resumes and holds every row.
TEST(LiveRecordingFaults, RawCaptureFaultIsReportedOnceAndItsFileStillDecodes)
{
  const std::string dir = tempDir("capture");
  SimulatedOptions so;
  so.simulation.task = sim::Task::ElbowFlexion;
  so.simulation.repetitions = 1;
  so.simulation.samplingRate = Rate;
  so.simulation.seed = 5;
  // 2x: a row is 5 ms of wall time. The capture stamps each device's bytes
  // when the driver hands them over, and its reader places a device's first
  // sample by that stamp, so at 10x (1 ms rows) a preempted driver thread
  // put a device one row off now and then on this loaded machine.
  so.speed = 2.0;
  so.loop = true;
  auto trial = std::make_shared<const sim::Result>(sim::simulate(so.simulation));
  const rlim_t limit = 200 * 1024;
  const ChildResult c = inChild(limit,
    [&](std::ostream& os)
    {
      SessionOptions o = recordingOptions(dir);
      o.rawCapture = true;
      LiveSession session(o);
      session.start(std::make_unique<SimulatedDriver>(trial, so));
      std::vector<Event> events;
      auto count = [&](const std::string& what)
      {
        std::size_t n = 0;
        for (const auto& e : events)
        {
          n += e.kind == Event::Kind::RecordingFault && e.message.find(what) != std::string::npos;
        }
        return n;
      };
      auto pollFor = [&](const std::function<bool()>& done)
      {
        const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
        while (!done() && std::chrono::steady_clock::now() < end)
        {
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
          session.poll();
          for (auto& e : session.takeEvents())
          {
            events.push_back(e);
          }
        }
        return done();
      };
      if (!pollFor(
            [&] { return count("raw capture stopped") > 0 && count("recording paused") > 0; }))
      {
        throw std::runtime_error("the capture and the recording did not both reach the limit");
      }
      raiseFileSizeLimit();
      if (!pollFor(
            [&]
            {
              for (const auto& e : events)
              {
                if (e.kind == Event::Kind::RecordingResumed)
                {
                  return true;
                }
              }
              return false;
            }))
      {
        throw std::runtime_error("no RecordingResumed event");
      }
      session.stop();
      for (auto& e : session.takeEvents())
      {
        events.push_back(e);
      }
      const SessionStats st = session.stats();
      os << "captureFaults " << count("raw capture") << "\n";
      os << "sessionRows " << session.sessionSamples() << "\n";
      os << "rowsRecorded " << st.rowsRecorded << "\nrowsNotRecorded " << st.rowsNotRecorded
         << "\n";
      os << "samplesDropped " << st.samplesDropped << "\n";
      os << "capturePath " << session.capturePath() << "\n";
      os << "motionPath " << session.motionPath() << "\n";
    });
  ASSERT_TRUE(exitedCleanly(c)) << describe(c);
  const Report& r = c.report;
  EXPECT_EQ(num(r, "captureFaults"), 1u) << c.text;
  EXPECT_EQ(num(r, "samplesDropped"), 0u);
  // The capture: whole records only, under the limit, decoding to the trial.
  const std::string cap = r.at("capturePath");
  ASSERT_TRUE(fs::exists(cap));
  EXPECT_LE(fs::file_size(cap), static_cast<std::uintmax_t>(limit));
  xbus::CaptureReport report;
  const SignalTable decoded = xbus::readCapture(cap, report);
  EXPECT_EQ(report.errors(), 0u);
  EXPECT_FALSE(report.cutOff) << "the capture ends on a whole record";
  EXPECT_GT(decoded.rows(), 10u);
  std::size_t compared = 0, wrong = 0;
  const std::size_t n = trial->imu.rows();
  for (const auto& s : trial->imu.signals)
  {
    const Signal* got = decoded.find(s.name());
    ASSERT_NE(got, nullptr) << s.name();
    for (std::size_t row = 0; row < decoded.rows(); ++row)
    {
      for (int k = 0; k < 3; ++k)
      {
        if (!std::isnan(got->at(row, k))) // the cut may end inside a row's devices
        {
          ++compared;
          wrong += got->at(row, k) != static_cast<double>(static_cast<float>(s.at(row % n, k)));
        }
      }
    }
  }
  EXPECT_GT(compared, 1000u);
  EXPECT_EQ(wrong, 0u);
  // The Motion-BIDS recording resumed and holds every row.
  const std::uint64_t rows = num(r, "sessionRows");
  const SignalTable rec = bids::read(r.at("motionPath"));
  EXPECT_EQ(rec.rows(), rows);
  EXPECT_EQ(num(r, "rowsRecorded"), rows);
  EXPECT_EQ(num(r, "rowsNotRecorded"), 0u);
  fs::remove_all(dir);
}

// Not a fault of the disk but the same rule seen from the session: every
// device gone for 10 s (longer than the 2 s window) and back with counters
// from 0: the recording does not jump in time, it has an n/a row for every
// row of the absence, so file row k stays session sample k.
TEST(LiveRecordingFaults, EveryDeviceGoneLeavesNaRowsNotATimeJump)
{
  const std::string dir = tempDir("gap");
  SessionOptions o = recordingOptions(dir); // window 2 s = 200 rows
  LiveSession session(o);
  auto owned = std::make_unique<HandDriver>();
  HandDriver* drv = owned.get();
  session.start(std::move(owned));
  for (std::uint32_t k = 0; k < 100; ++k)
  {
    drv->push(k);
  }
  session.poll();
  drv->event(Event::Kind::DeviceLost, 0);
  drv->event(Event::Kind::DeviceLost, 1);
  session.poll();
  // Both back 10 s later, their counters from 0 again (power cycled).
  drv->event(Event::Kind::DeviceRejoined, 0);
  drv->event(Event::Kind::DeviceRejoined, 1);
  for (std::uint32_t k = 0; k < 100; ++k)
  {
    drv->push(k, 10.0);
  }
  session.poll();
  session.stop();
  const std::int64_t rows = session.sessionSamples();
  const SignalTable rec = bids::read(session.motionPath());
  ASSERT_EQ(static_cast<std::int64_t>(rec.rows()), rows)
    << "one file row per session row, the gap included";
  std::size_t values = 0, na = 0, other = 0;
  std::int64_t backAt = -1;
  for (std::size_t r = 0; r < rec.rows(); ++r)
  {
    EXPECT_EQ(rec.time[r], static_cast<double>(r) / Rate);
    const Signal* acc = rec.find("p1_ACCEL");
    ASSERT_NE(acc, nullptr);
    if (r < 100)
    {
      values += rowKind(rec, r) == RowKind::Values;
    }
    else if (std::isnan(acc->at(r, 1)))
    {
      na += rowKind(rec, r) == RowKind::NA;
    }
    else
    {
      backAt = backAt < 0 ? static_cast<std::int64_t>(r) : backAt;
      // After the return: sample k = r - backAt of device 1, acc (1, k, 1).
      other += acc->at(r, 0) == 1.0 && acc->at(r, 1) == static_cast<double>(r - backAt) &&
        acc->at(r, 2) == 1.0;
    }
  }
  EXPECT_EQ(values, 100u);
  EXPECT_GE(backAt, 1000);
  EXPECT_EQ(na, static_cast<std::size_t>(backAt - 100)) << "the gap is n/a rows";
  EXPECT_EQ(other, static_cast<std::size_t>(rows - backAt));
  EXPECT_EQ(session.stats().rowsNotRecorded, 0u);
  fs::remove_all(dir);
}
