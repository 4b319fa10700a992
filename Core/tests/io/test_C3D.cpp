// SPDX-License-Identifier: BSD-3-Clause
// The C3D and TRC readers. References: the same trial as C3D and as OpenSim TRC
// (written by another tool) from opensim-core's test data, and files written here
// byte by byte after the format's definition in every processor format and storage, with
// values known beforehand.
#include "imu/io/C3D.h"
#include "imu/io/TRC.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace imu;

namespace
{
const std::string kDir = std::string(IMU_SOURCE_DIR) + "/Data/c3d-walking2/sourcedata/";

// ---- a minimal C3D writer (the test's own, after the format's definition) ----
struct Writer
{
  c3d::Processor proc = c3d::Processor::Intel;
  std::vector<unsigned char> b;

  void u8(std::size_t at, int v) { b.at(at) = static_cast<unsigned char>(v & 0xFF); }
  void i16(std::size_t at, int v)
  {
    const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
    if (proc == c3d::Processor::MIPS)
    {
      b.at(at) = static_cast<unsigned char>(u >> 8);
      b.at(at + 1) = static_cast<unsigned char>(u & 0xFF);
    }
    else
    {
      b.at(at) = static_cast<unsigned char>(u & 0xFF);
      b.at(at + 1) = static_cast<unsigned char>(u >> 8);
    }
  }
  void f32(std::size_t at, float v)
  {
    if (proc == c3d::Processor::DEC)
    {
      v *= 4.0f;
    }
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    unsigned char e[4] = { static_cast<unsigned char>(u & 0xFF),
      static_cast<unsigned char>((u >> 8) & 0xFF), static_cast<unsigned char>((u >> 16) & 0xFF),
      static_cast<unsigned char>(u >> 24) };
    if (proc == c3d::Processor::MIPS)
    {
      for (int k = 0; k < 4; ++k)
      {
        b.at(at + k) = e[3 - k];
      }
    }
    else if (proc == c3d::Processor::DEC)
    {
      // VAX F: the IEEE value x 4 with its 16-bit halves swapped
      b.at(at) = e[2];
      b.at(at + 1) = e[3];
      b.at(at + 2) = e[0];
      b.at(at + 3) = e[1];
    }
    else
    {
      for (int k = 0; k < 4; ++k)
      {
        b.at(at + k) = e[k];
      }
    }
  }
};

struct Param
{
  std::string group, name;
  int type; // -1, 1, 2, 4
  std::vector<int> dims;
  std::vector<double> numbers;
  std::vector<std::string> strings; // for type -1: padded to dims[0]
};

struct Spec
{
  c3d::Processor proc = c3d::Processor::Intel;
  bool floats = false;
  int frames = 5;
  double rate = 100.0;
  int firstFrame = 1;
  double scale = 0.1; // mm per integer unit
  std::vector<std::string> labels = { "LASI", "RASI", "LKNE" };
  int analogChannels = 2;
  int analogPerFrame = 2;
  bool unsignedAnalog = false;
  // overrides for bad-input tests
  int pointFramesParam = -1;     // POINT:FRAMES; -1: frames
  int labelCount = -1;           // how many labels are written; -1: all
  int parameterBlocks = -1;      // -1: what is needed
  int processorByte = -1;        // -1: proc
  long long truncateTo = -1;     // cut the file
  bool parameterPastEnd = false; // one parameter's data run past the section
};

/// True marker position (mm) of point p, frame k, axis c.
double truthMm(int p, int k, int c)
{
  return 100.0 * (p + 1) + 10.0 * k + (c == 0 ? 1.5 : c == 1 ? -2.3 : 1000.25);
}
bool occluded(int p, int k)
{
  return p == 1 && k == 2;
}
double rawAnalog(int ch, int sample)
{
  return 100.0 * (ch + 1) + sample * 3.0 - 50.0;
}

std::vector<unsigned char> writeC3D(const Spec& s)
{
  const int points = static_cast<int>(s.labels.size());
  std::vector<Param> params;
  auto chars =
    [](const std::string& g, const std::string& n, const std::vector<std::string>& v, int width)
  {
    Param p{ g, n, -1, { width, static_cast<int>(v.size()) }, {}, v };
    if (v.size() == 1)
    {
      p.dims = { width };
    }
    return p;
  };
  const int nl = s.labelCount >= 0 ? s.labelCount : points;
  std::vector<std::string> labels(s.labels.begin(), s.labels.begin() + nl);
  params.push_back({ "POINT", "USED", 2, {}, { double(points) }, {} });
  params.push_back({ "POINT", "SCALE", 4, {}, { s.floats ? -s.scale : s.scale }, {} });
  params.push_back({ "POINT", "RATE", 4, {}, { s.rate }, {} });
  params.push_back({ "POINT", "FRAMES", 2, {},
    { double(s.pointFramesParam >= 0 ? s.pointFramesParam : s.frames) }, {} });
  params.push_back(chars("POINT", "UNITS", { "mm" }, 2));
  params.push_back(chars("POINT", "LABELS", labels, 4));
  params.push_back({ "ANALOG", "USED", 2, {}, { double(s.analogChannels) }, {} });
  params.push_back({ "ANALOG", "RATE", 4, {}, { s.rate * s.analogPerFrame }, {} });
  params.push_back({ "ANALOG", "GEN_SCALE", 4, {}, { 0.5 }, {} });
  params.push_back({ "ANALOG", "SCALE", 4, { 2 }, { 0.01, -0.02 }, {} });
  params.push_back({ "ANALOG", "OFFSET", 2, { 2 }, { 10, -20 }, {} });
  params.push_back(chars("ANALOG", "LABELS", { "Fz1", "EMG1" }, 4));
  params.push_back(chars("ANALOG", "UNITS", { "N", "V" }, 1));
  if (s.unsignedAnalog)
  {
    params.push_back(chars("ANALOG", "FORMAT", { "UNSIGNED" }, 8));
  }
  params.push_back({ "EVENT", "USED", 2, {}, { 2 }, {} });
  params.push_back(chars("EVENT", "CONTEXTS", { "Left", "Right" }, 5));
  params.push_back(chars("EVENT", "LABELS", { "Foot Strike", "Foot Off" }, 11));
  params.push_back({ "EVENT", "TIMES", 4, { 2, 2 }, { 0, 0.02, 1, 0.03 }, {} });

  // The parameter section's bytes.
  Writer pw;
  pw.proc = s.proc;
  std::vector<unsigned char> sec(4, 0);
  std::vector<std::string> groups;
  for (const auto& p : params)
  {
    if (std::find(groups.begin(), groups.end(), p.group) == groups.end())
    {
      groups.push_back(p.group);
    }
  }
  auto put16 = [&](std::vector<unsigned char>& v, int x)
  {
    Writer w;
    w.proc = s.proc;
    w.b.assign(2, 0);
    w.i16(0, x);
    v.insert(v.end(), w.b.begin(), w.b.end());
  };
  for (std::size_t g = 0; g < groups.size(); ++g)
  {
    const std::string& gn = groups[g];
    sec.push_back(static_cast<unsigned char>(gn.size()));
    sec.push_back(static_cast<unsigned char>(-(int(g) + 1)));
    sec.insert(sec.end(), gn.begin(), gn.end());
    put16(sec, 3); // to the next entry: this word, the description length byte
    sec.push_back(0);
  }
  for (std::size_t k = 0; k < params.size(); ++k)
  {
    const Param& p = params[k];
    const int gid = int(std::find(groups.begin(), groups.end(), p.group) - groups.begin()) + 1;
    std::vector<unsigned char> data;
    data.push_back(static_cast<unsigned char>(p.type));
    data.push_back(static_cast<unsigned char>(p.dims.size()));
    for (int d : p.dims)
    {
      data.push_back(static_cast<unsigned char>(d));
    }
    if (p.type == -1)
    {
      const int width = p.dims.empty() ? 1 : p.dims[0];
      for (const auto& str : p.strings)
      {
        std::string padded = str;
        padded.resize(static_cast<std::size_t>(width), ' ');
        data.insert(data.end(), padded.begin(), padded.end());
      }
    }
    else
    {
      Writer w;
      w.proc = s.proc;
      w.b.assign(p.numbers.size() * static_cast<std::size_t>(std::abs(p.type)), 0);
      for (std::size_t i = 0; i < p.numbers.size(); ++i)
      {
        if (p.type == 2)
          w.i16(2 * i, static_cast<int>(p.numbers[i]));
        else if (p.type == 4)
          w.f32(4 * i, static_cast<float>(p.numbers[i]));
        else
          w.u8(i, static_cast<int>(p.numbers[i]));
      }
      data.insert(data.end(), w.b.begin(), w.b.end());
    }
    if (s.parameterPastEnd && k + 1 == params.size())
    {
      data[2] = 250; // dimension: far more data than the section holds
      data[3] = 250;
    }
    data.push_back(0); // description length
    sec.push_back(static_cast<unsigned char>(p.name.size()));
    sec.push_back(static_cast<unsigned char>(gid));
    sec.insert(sec.end(), p.name.begin(), p.name.end());
    put16(sec, k + 1 == params.size() ? 0 : int(2 + data.size()));
    sec.insert(sec.end(), data.begin(), data.end());
  }
  const int pblocks = s.parameterBlocks >= 0 ? s.parameterBlocks : int((sec.size() + 511) / 512);
  sec.resize(static_cast<std::size_t>(std::max(pblocks, 1)) * 512, 0);
  sec[1] = 0x50;
  sec[2] = static_cast<unsigned char>(pblocks);
  sec[3] = static_cast<unsigned char>(s.processorByte >= 0 ? s.processorByte : int(s.proc));

  const int dataBlock = 2 + std::max(pblocks, 1);
  const std::size_t word = s.floats ? 4 : 2;
  const std::size_t frameBytes = (points * 4 + s.analogChannels * s.analogPerFrame) * word;
  Writer w;
  w.proc = s.proc;
  w.b.assign(512, 0);
  w.u8(0, 2);
  w.u8(1, 0x50);
  w.i16(2, points);
  w.i16(4, s.analogChannels * s.analogPerFrame);
  w.i16(6, s.firstFrame);
  w.i16(8, s.firstFrame + s.frames - 1);
  w.f32(12, static_cast<float>(s.floats ? -s.scale : s.scale));
  w.i16(16, dataBlock);
  w.i16(18, s.analogPerFrame);
  w.f32(20, static_cast<float>(s.rate));
  w.b.insert(w.b.end(), sec.begin(), sec.end());
  const std::size_t dstart = w.b.size();
  w.b.resize(dstart + frameBytes * s.frames, 0);
  for (int k = 0; k < s.frames; ++k)
  {
    std::size_t at = dstart + k * frameBytes;
    for (int p = 0; p < points; ++p)
    {
      for (int c = 0; c < 4; ++c)
      {
        const double v = c < 3 ? truthMm(p, k, c) : (occluded(p, k) ? -1.0 : double(0x0300 | 7));
        if (s.floats)
          w.f32(at, static_cast<float>(c < 3 ? v : v));
        else
          w.i16(at, static_cast<int>(c < 3 ? std::lround(v / s.scale) : v));
        at += word;
      }
    }
    for (int a = 0; a < s.analogPerFrame; ++a)
    {
      for (int ch = 0; ch < s.analogChannels; ++ch)
      {
        const double raw =
          rawAnalog(ch, k * s.analogPerFrame + a) + (s.unsignedAnalog ? 40000.0 : 0.0);
        if (s.floats)
          w.f32(at, static_cast<float>(raw));
        else
          w.i16(at, static_cast<int>(raw));
        at += word;
      }
    }
  }
  if (s.truncateTo >= 0)
  {
    w.b.resize(static_cast<std::size_t>(s.truncateTo));
  }
  return w.b;
}

std::string errorOf(const Spec& s)
{
  try
  {
    c3d::parse(writeC3D(s), "bad.c3d");
  }
  catch (const imu::Error& e)
  {
    return e.what();
  }
  return "";
}

/// Half a unit in the 5th significant digit: the TRC's printed precision (%g-like).
double printedHalfUnit(double mm)
{
  if (mm == 0.0)
  {
    return 0.5e-4;
  }
  return 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(mm))) - 4.0);
}
} // namespace

TEST(C3D, WalkingTrialMatchesTheSameTrialAsTRC)
{
  const c3d::File f = c3d::read(kDir + "walking2.c3d");
  EXPECT_EQ(f.processor, c3d::Processor::Intel);
  EXPECT_TRUE(f.floatData);
  EXPECT_EQ(f.labels.size(), 44u);
  EXPECT_DOUBLE_EQ(f.pointRate, 250.0);
  EXPECT_EQ(f.frames, 1249u);
  EXPECT_DOUBLE_EQ(f.analogRate, 2000.0);
  const SignalTable m = c3d::markerTable(f);
  const SignalTable t = trc::read(kDir + "std_walking2_markers.trc");
  ASSERT_EQ(t.signals.size(), 44u);
  std::size_t compared = 0, bothMissing = 0;
  for (std::size_t r = 0; r < t.rows(); ++r)
  {
    // the TRC holds every 10th frame; find the C3D frame at the same time
    const std::size_t k = static_cast<std::size_t>(std::lround(t.time[r] * f.pointRate));
    ASSERT_LT(k, m.rows());
    ASSERT_NEAR(m.time[k], t.time[r], 1e-9);
    for (const Signal& s : t.signals)
    {
      const Signal* c = m.find(s.name());
      ASSERT_NE(c, nullptr) << s.name();
      for (int a = 0; a < 3; ++a)
      {
        const double want = s.at(r, a), got = c->at(k, a);
        if (std::isnan(want))
        {
          EXPECT_TRUE(std::isnan(got)) << s.name() << " row " << r;
          bothMissing += std::isnan(got);
          continue;
        }
        ASSERT_FALSE(std::isnan(got)) << s.name() << " row " << r;
        // the printed precision, plus the rounding of the C3D's 32-bit floats
        EXPECT_NEAR(got * 1000.0, want * 1000.0,
          printedHalfUnit(want * 1000.0) + std::abs(want) * 1000.0 * 1.2e-7)
          << s.name() << " row " << r << " axis " << a;
        ++compared;
      }
    }
  }
  std::printf(
    "walking2: %zu coordinates agree with the TRC to its printed precision, %zu missing in both\n",
    compared, bothMissing);
  EXPECT_EQ(compared + bothMissing, t.rows() * 44u * 3u);
  EXPECT_GT(compared, 8000u);
  const SignalTable an = c3d::analogTable(f);
  EXPECT_EQ(an.rows(), 1249u * 8u);
  EXPECT_EQ(an.signals.size(), 12u);
}

TEST(C3D, EveryProcessorAndStorage)
{
  for (auto proc : { c3d::Processor::Intel, c3d::Processor::DEC, c3d::Processor::MIPS })
  {
    for (bool floats : { false, true })
    {
      Spec s;
      s.proc = proc;
      s.floats = floats;
      s.firstFrame = 11;
      const c3d::File f = c3d::parse(writeC3D(s), "test.c3d");
      const std::string what = std::string(proc == c3d::Processor::Intel ? "Intel"
                                   : proc == c3d::Processor::DEC         ? "DEC"
                                                                         : "MIPS") +
        (floats ? " float" : " integer");
      ASSERT_EQ(f.labels, s.labels) << what;
      ASSERT_EQ(f.frames, 5u) << what;
      EXPECT_DOUBLE_EQ(f.pointRate, 100.0) << what;
      const SignalTable m = c3d::markerTable(f);
      EXPECT_NEAR(m.time[0], 0.10, 1e-12) << what << ": frame 11 at (11 - 1) / 100 s";
      for (int k = 0; k < 5; ++k)
      {
        for (int p = 0; p < 3; ++p)
        {
          for (int c = 0; c < 3; ++c)
          {
            const double got = f.point(static_cast<std::size_t>(k), static_cast<std::size_t>(p), c);
            if (occluded(p, k))
            {
              EXPECT_TRUE(std::isnan(got)) << what;
            }
            else
            {
              // integers: quantised to the scale (0.1 mm); floats: float precision
              EXPECT_NEAR(got, truthMm(p, k, c) / 1000.0, floats ? 1e-6 : 0.05e-3 * 1.001)
                << what << " point " << p << " frame " << k << " axis " << c;
            }
          }
          if (!occluded(p, k))
          {
            EXPECT_NEAR(f.residuals[k * 3 + p], 7 * s.scale, 1e-6) << what;
          }
        }
      }
      const SignalTable a = c3d::analogTable(f);
      ASSERT_EQ(a.rows(), 10u) << what;
      EXPECT_NEAR(a.time[1] - a.time[0], 1.0 / 200.0, 1e-12);
      const double scale[2] = { 0.01, -0.02 }, offset[2] = { 10, -20 };
      for (int ch = 0; ch < 2; ++ch)
      {
        for (std::size_t i = 0; i < 10; ++i)
        {
          const double want = (rawAnalog(ch, int(i)) - offset[ch]) * scale[ch] * 0.5;
          EXPECT_NEAR(a.signals[static_cast<std::size_t>(ch)].values[i], want, 1e-6) << what;
        }
      }
      EXPECT_EQ(a.signals[0].unit, "N");
      ASSERT_EQ(f.events.size(), 2u) << what;
      EXPECT_EQ(f.events[0].context, "Left");
      EXPECT_EQ(f.events[0].label, "Foot Strike");
      EXPECT_NEAR(f.events[0].time, 0.02, 1e-6);
      EXPECT_NEAR(f.events[1].time, 60.03, 1e-4) << "1 min 0.03 s";
    }
  }
}

/// Not a test: writes this file's C3D files to IMU_WRITE_C3D_SEEDS (default the current
/// folder); the fuzz target's committed seeds (Testing/Fuzz/seeds/c3d) were made with
///   IMU_WRITE_C3D_SEEDS=Testing/Fuzz/seeds/c3d build/Core/tests/imu_io_tests \
///     --gtest_also_run_disabled_tests --gtest_filter='*WriteFuzzSeeds'
TEST(C3D, DISABLED_WriteFuzzSeeds)
{
  const char* env = std::getenv("IMU_WRITE_C3D_SEEDS");
  const char* dir = env ? env : ".";
  for (auto proc : { c3d::Processor::Intel, c3d::Processor::DEC, c3d::Processor::MIPS })
  {
    for (bool floats : { false, true })
    {
      Spec s;
      s.proc = proc;
      s.floats = floats;
      s.frames = 3;
      s.unsignedAnalog = proc == c3d::Processor::DEC && !floats;
      const std::vector<unsigned char> b = writeC3D(s);
      const std::string name = std::string(dir) + "/" +
        (proc == c3d::Processor::Intel    ? "intel"
            : proc == c3d::Processor::DEC ? "dec"
                                          : "mips") +
        (floats ? "-float" : "-integer") + ".c3d";
      std::ofstream(name, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    }
  }
}

TEST(C3D, AnInfiniteCoordinateIsReadAsNotSeenAndSaid)
{
  Spec s;
  s.floats = true;
  std::vector<unsigned char> b = writeC3D(s);
  // frame 2 (index 1), point 0, x: an IEEE infinity in the Intel layout
  const std::size_t frameBytes = (3 * 4 + 2 * 2) * 4;
  const std::size_t dataBlock = b[16] | (b[17] << 8); // header word 9, Intel
  const std::size_t at = (dataBlock - 1) * 512 + 1 * frameBytes;
  const unsigned char inf[4] = { 0x00, 0x00, 0x80, 0x7F };
  std::memcpy(&b[at], inf, 4);
  const c3d::File f = c3d::parse(b, "inf.c3d");
  EXPECT_TRUE(std::isnan(f.point(1, 0, 0)));
  EXPECT_TRUE(std::isnan(f.point(1, 0, 2))) << "the whole point, not one coordinate";
  EXPECT_FALSE(std::isnan(f.point(2, 0, 0)));
  ASSERT_FALSE(f.notes.empty());
  EXPECT_NE(f.notes.back().find("1 point samples are not finite"), std::string::npos)
    << f.notes.back();
}

TEST(C3D, UnsignedAnalog)
{
  Spec s;
  s.unsignedAnalog = true;
  const c3d::File f = c3d::parse(writeC3D(s), "u.c3d");
  const SignalTable a = c3d::analogTable(f);
  EXPECT_NEAR(
    a.signals[0].values[0], (rawAnalog(0, 0) + 40000.0 - 10.0) * 0.01 * 0.5, 1e-5); // float32 scale
}

TEST(C3D, BadInputNamesTheFileAndTheFault)
{
  struct Case
  {
    const char* what;
    Spec spec;
    const char* expect;
  };
  std::vector<Case> cases;
  {
    Spec s;
    s.truncateTo = 512 + 512 + 100;
    cases.push_back({ "truncated data", s, "data section" });
  }
  {
    Spec s;
    s.truncateTo = 300;
    cases.push_back({ "shorter than the header", s, "header" });
  }
  {
    Spec s;
    s.parameterPastEnd = true;
    cases.push_back({ "parameter past the end", s, "run past the end of the parameter section" });
  }
  {
    Spec s;
    s.pointFramesParam = 7;
    cases.push_back({ "frame counts disagree", s, "POINT:FRAMES" });
  }
  {
    Spec s;
    s.processorByte = 90;
    cases.push_back({ "unknown processor", s, "processor type 90" });
  }
  {
    Spec s;
    s.labelCount = 2;
    cases.push_back({ "too few labels", s, "2 labels for 3 points" });
  }
  for (const auto& c : cases)
  {
    const std::string e = errorOf(c.spec);
    EXPECT_NE(e.find("bad.c3d"), std::string::npos) << c.what << ": " << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.what << ": " << e;
  }
  {
    // the parameter section's header claims 200 blocks
    std::vector<unsigned char> b = writeC3D(Spec());
    b[512 + 2] = 200;
    try
    {
      c3d::parse(b, "bad.c3d");
      ADD_FAILURE() << "accepted a parameter section past the end";
    }
    catch (const c3d::Error& e)
    {
      EXPECT_NE(std::string(e.what()).find("parameter section (200 blocks"), std::string::npos)
        << e.what();
    }
  }
  // not a C3D at all
  std::vector<unsigned char> junk(1024, 'a');
  EXPECT_THROW(c3d::parse(junk, "junk.c3d"), c3d::Error);
}

TEST(C3D, RandomCorruptionNeverCrashes)
{
  // every single-byte change of a small valid file either reads or throws imu::Error
  const std::vector<unsigned char> good = writeC3D(Spec());
  std::size_t errors = 0;
  for (std::size_t at = 0; at < good.size(); at += 3)
  {
    for (int v : { 0, 0x7F, 0x80, 0xFF })
    {
      std::vector<unsigned char> b = good;
      b[at] = static_cast<unsigned char>(v);
      try
      {
        c3d::parse(b, "x.c3d");
      }
      catch (const imu::Error&)
      {
        ++errors;
      }
    }
  }
  EXPECT_GT(errors, 0u);
}

TEST(TRC, BadInputNamesTheLine)
{
  const std::string path = ::testing::TempDir() + "bad.trc";
  auto write = [&](const std::string& text) { std::ofstream(path) << text; };
  const std::string head = "PathFileType\t4\t(X/Y/Z)\tbad.trc\n"
                           "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
                           "100\t100\t2\t1\tmm\n"
                           "Frame#\tTime\tA\t\t\n"
                           "\t\tX1\tY1\tZ1\n\n";
  write(head + "1\t0\t1\t2\t3\n2\t0.01\t4\t5\tx\n");
  try
  {
    trc::read(path);
    FAIL();
  }
  catch (const imu::Error& e)
  {
    EXPECT_EQ(e.line(), 8u) << e.what();
    EXPECT_EQ(e.column(), 5u) << e.what();
  }
  write(head + "1\t0\t1\t2\t3\n");
  EXPECT_THROW(trc::read(path), imu::Error); // NumFrames 2, one row
  write(head + "1\t0\t1\t2\t3\n2\t0.01\t4\t5\t6\n");
  const SignalTable t = trc::read(path);
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_DOUBLE_EQ(t.signals[0].at(1, 2), 0.006);
}
