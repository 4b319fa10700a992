// SPDX-License-Identifier: BSD-3-Clause
// The C3D reader on files written by the optical systems themselves: C3D.ORG's
// sample collection (Data/c3d-samples/, its README lists each file's maker). What is
// checked is known independently of this reader: the format suite holds the same trial
// in every processor format and storage (they must agree), the header-pointer suite the
// same data at other block positions, and each manufacturer's readme states its format
// and faults; on the Vicon file, distances Vicon's own Plug-in-Gait model keeps fixed
// (a joint centre to its marker) must come out constant.
#include "imu/io/C3D.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace imu;

namespace
{
const std::string kDir = std::string(IMU_SOURCE_DIR) + "/Data/c3d-samples/sourcedata/";

c3d::File load(const std::string& rel)
{
  return c3d::read(kDir + rel);
}

bool hasNote(const c3d::File& f, const std::string& text)
{
  return std::any_of(f.notes.begin(), f.notes.end(),
    [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

/// Largest difference of two files' points and analog samples (same layout); NaN must
/// match NaN.
void expectSameData(const c3d::File& a, const c3d::File& b, double pointTol, double analogTol,
  const std::string& what)
{
  ASSERT_EQ(a.labels, b.labels) << what;
  ASSERT_EQ(a.frames, b.frames) << what;
  ASSERT_EQ(a.points.size(), b.points.size()) << what;
  ASSERT_EQ(a.analog.size(), b.analog.size()) << what;
  double dp = 0.0, da = 0.0;
  std::size_t nanMismatch = 0;
  for (std::size_t i = 0; i < a.points.size(); ++i)
  {
    if (std::isnan(a.points[i]) != std::isnan(b.points[i]))
    {
      ++nanMismatch;
    }
    else if (!std::isnan(a.points[i]))
    {
      dp = std::max(dp, std::abs(a.points[i] - b.points[i]));
    }
  }
  for (std::size_t i = 0; i < a.analog.size(); ++i)
  {
    da = std::max(da, std::abs(a.analog[i] - b.analog[i]));
  }
  EXPECT_EQ(nanMismatch, 0u) << what;
  EXPECT_LE(dp, pointTol) << what;
  EXPECT_LE(da, analogTol) << what;
  ASSERT_EQ(a.events.size(), b.events.size()) << what;
  for (std::size_t e = 0; e < a.events.size(); ++e)
  {
    EXPECT_EQ(a.events[e].label, b.events[e].label) << what;
    EXPECT_NEAR(a.events[e].time, b.events[e].time, 1e-6) << what;
  }
}

/// Spread (max - min) of the distance between two points over the frames both are seen.
double distanceSpread(const c3d::File& f, const std::string& p, const std::string& q, double* mean)
{
  const auto ip = std::find(f.labels.begin(), f.labels.end(), p) - f.labels.begin();
  const auto iq = std::find(f.labels.begin(), f.labels.end(), q) - f.labels.begin();
  EXPECT_LT(static_cast<std::size_t>(ip), f.labels.size()) << p;
  EXPECT_LT(static_cast<std::size_t>(iq), f.labels.size()) << q;
  double lo = 1e9, hi = -1e9, sum = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < f.frames; ++k)
  {
    double d2 = 0.0;
    for (int c = 0; c < 3; ++c)
    {
      const double d =
        f.point(k, static_cast<std::size_t>(ip), c) - f.point(k, static_cast<std::size_t>(iq), c);
      d2 += d * d;
    }
    if (std::isnan(d2))
    {
      continue;
    }
    lo = std::min(lo, std::sqrt(d2));
    hi = std::max(hi, std::sqrt(d2));
    sum += std::sqrt(d2);
    ++n;
  }
  EXPECT_GT(n, f.frames / 2) << p << "-" << q;
  *mean = n ? sum / double(n) : 0.0;
  return hi - lo;
}
}

TEST(C3DSamples, FormatSuiteAgreesAcrossProcessorsAndStorage)
{
  // sample01: one AMASS trial in Intel (p), DEC (v), MIPS/SGI (s) as integers (i) and
  // floats (r). The same storage must agree exactly across processors; integers and
  // floats to the integer storage's step (POINT:SCALE).
  const c3d::File pi = load("sample01/Eb015pi.c3d");
  EXPECT_EQ(pi.processor, c3d::Processor::Intel);
  EXPECT_FALSE(pi.floatData);
  EXPECT_EQ(pi.frames, 450u);
  EXPECT_EQ(pi.labels.size(), 26u);
  EXPECT_DOUBLE_EQ(pi.pointRate, 50.0);
  EXPECT_DOUBLE_EQ(pi.analogRate, 200.0);
  for (const char* name : { "sample01/Eb015vi.c3d", "sample01/Eb015si.c3d" })
  {
    const c3d::File f = load(name);
    EXPECT_FALSE(f.floatData) << name;
    expectSameData(pi, f, 0.0, 0.0, name);
  }
  const c3d::File pr = load("sample01/Eb015pr.c3d");
  EXPECT_TRUE(pr.floatData);
  for (const char* name : { "sample01/Eb015vr.c3d", "sample01/Eb015sr.c3d" })
  {
    expectSameData(pr, load(name), 0.0, 0.0, name);
  }
  EXPECT_EQ(load("sample01/Eb015vi.c3d").processor, c3d::Processor::DEC);
  EXPECT_EQ(load("sample01/Eb015si.c3d").processor, c3d::Processor::MIPS);
  // integers vs floats: within one integer step (mm -> m)
  expectSameData(pi, pr, pi.pointScale * 1e-3, 1e-3, "Eb015pi vs Eb015pr");
}

TEST(C3DSamples, HeaderPointersPlaceTheSections)
{
  // sample08: the same data as Eb015pi with the parameter and data sections moved
  // (extra blocks before, after, and around the parameters); only the header's
  // pointers say where.
  const c3d::File ref = load("sample01/Eb015pi.c3d");
  for (const char* name :
    { "sample08/TESTBPI.c3d", "sample08/TESTCPI.c3d", "sample08/TESTDPI.c3d" })
  {
    const c3d::File f = load(name);
    expectSameData(ref, f, 0.0, 0.0, name);
  }
}

TEST(C3DSamples, ABrokenParameterLinkIsRepairedAndSaid)
{
  // sample02: the SGI file stores one entry's link (POINT:LABELS) byte-swapped; the
  // Intel file of the same trial is the reference.
  const c3d::File pc = load("sample02/pc_int.c3d");
  const c3d::File sgi = load("sample02/sgi_int.c3d");
  EXPECT_EQ(sgi.processor, c3d::Processor::MIPS);
  expectSameData(pc, sgi, 0.0, 0.0, "sgi_int vs pc_int");
  EXPECT_TRUE(hasNote(sgi, "LABELS")) << "the repair is reported";
  EXPECT_TRUE(pc.notes.empty());
}

TEST(C3DSamples, EachManufacturersFileReads)
{
  struct Expect
  {
    const char* file;
    const char* maker;
    c3d::Processor proc;
    bool floats;
    double rate;
    std::size_t points;
    const char* note; // a repair the readme makes us expect ("" = none needed)
  };
  const Expect cases[] = {
    // Motion Analysis Corporation, "SGI INT format", duplicate labels
    { "sample06/MACsample.c3d", "Motion Analysis", c3d::Processor::MIPS, false, 60.0, 33,
      "repeats" },
    // Vicon Workstation with Plug-in-Gait outputs
    { "sample09/PlugInC3D.c3d", "Vicon", c3d::Processor::DEC, false, 60.0, 86, "" },
    // Peak Performance, "PC REAL format", POINT:UNITS cut to 4 characters, too small
    // a parameter block count
    { "sample15/FP1.C3D", "Peak Performance", c3d::Processor::Intel, true, 60.0, 8, "run past" },
    // BKIN Technologies Dexterit-E (a robot exoskeleton), units m
    { "sample22/BKINtechnologies.c3d", "BKIN", c3d::Processor::Intel, true, 1000.0, 2, "" },
    // Innovative Sports Training MotionMonitor: header word 3 holds the channel count
    { "sample24/MotionMonitorC3D.c3d", "MotionMonitor", c3d::Processor::Intel, true, 140.0, 8,
      "word 3" },
    // BTS, the corrected file
    { "sample28/type1.C3D", "BTS", c3d::Processor::Intel, true, 100.0, 28, "" },
    // Qualisys Track Manager (PAF gait module), Plug-in-Gait full-body markers
    { "qualisys/Gait - CGM2 1.c3d", "Qualisys", c3d::Processor::Intel, true, 100.0, 49, "" },
  };
  for (const auto& c : cases)
  {
    SCOPED_TRACE(c.file);
    const c3d::File f = load(c.file);
    EXPECT_EQ(f.processor, c.proc) << c.maker;
    EXPECT_EQ(f.floatData, c.floats) << c.maker;
    EXPECT_DOUBLE_EQ(f.pointRate, c.rate) << c.maker;
    EXPECT_EQ(f.labels.size(), c.points) << c.maker;
    EXPECT_GT(f.frames, 100u);
    if (*c.note)
    {
      EXPECT_TRUE(hasNote(f, c.note)) << c.maker;
    }
    // positions of a person or robot in a lab: within 10 m, some seen
    std::size_t seen = 0;
    double far = 0.0;
    for (double v : f.points)
    {
      if (!std::isnan(v))
      {
        ++seen;
        far = std::max(far, std::abs(v));
      }
    }
    EXPECT_GT(seen, f.points.size() / 4) << c.maker;
    EXPECT_LT(far, 10.0) << c.maker;
    EXPECT_GT(far, 0.3) << c.maker;
  }
}

TEST(C3DSamples, ViconJointCentresKeepTheirDistances)
{
  // PlugInC3D (DEC integers, POINT:SCALE 0.0966): Plug-in-Gait places each knee joint
  // centre (LFEO/RFEO) at a fixed offset from the knee marker and each hip centre
  // (LFEP/RFEP) fixed in the pelvis (so at a fixed distance from the ASIS marker): a wrong
  // decoding of DEC integers or of the scale would not keep them constant.
  const c3d::File f = load("sample09/PlugInC3D.c3d");
  for (const char* side : { "L", "R" })
  {
    const std::string s = side;
    double kneeOffset = 0.0, thigh = 0.0, hipToAsis = 0.0;
    EXPECT_LT(distanceSpread(f, s + "FEO", s + "KNE", &kneeOffset), 0.002) << side;
    // (through the pelvis frame, so with the three pelvis markers' noise: 4 mm)
    EXPECT_LT(distanceSpread(f, s + "FEP", s + "ASI", &hipToAsis), 0.004) << side;
    distanceSpread(f, s + "FEO", s + "FEP", &thigh);
    EXPECT_GT(kneeOffset, 0.03) << side; // half a knee width plus a marker radius
    EXPECT_LT(kneeOffset, 0.10) << side;
    EXPECT_GT(hipToAsis, 0.05) << side;
    EXPECT_LT(hipToAsis, 0.20) << side;
    EXPECT_GT(thigh, 0.30) << side; // an adult's femur
    EXPECT_LT(thigh, 0.55) << side;
  }
  // the events (Vicon's EVENT group): 8 foot strikes and foot offs, in time order
  ASSERT_EQ(f.events.size(), 8u);
  EXPECT_EQ(f.events[0].context, "Right");
  EXPECT_EQ(f.events[0].label, "Foot Strike");
  EXPECT_NEAR(f.events[0].time, 1.11667, 1e-4);
}

TEST(C3DSamples, FilesWithFaultsAreErrorsThatSayWhat)
{
  struct Bad
  {
    const char* file;
    const char* expect;
  };
  const Bad cases[] = {
    // PhoeniX: the readme lists POINT:DATA_START 0 and other faults; its frame counts
    // disagree as well (POINT:FRAMES 500, the header's range 499)
    { "sample13/Dance.c3d", "POINT:FRAMES" },
    // PhaseSpace: "a 3D data block but no parameters to describe the data"
    { "sample20/phasespace_sample.c3d", "parameter section header" },
  };
  for (const auto& c : cases)
  {
    try
    {
      load(c.file);
      ADD_FAILURE() << c.file << " read without an error";
    }
    catch (const c3d::Error& e)
    {
      const std::string m = e.what();
      EXPECT_NE(m.find(c.file), std::string::npos) << m;
      EXPECT_NE(m.find(c.expect), std::string::npos) << m;
    }
  }
}
