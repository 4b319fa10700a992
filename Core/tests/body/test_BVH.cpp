// SPDX-License-Identifier: BSD-3-Clause
// The BVH writer: a BVH reader written here after the format's definition (hierarchy of
// OFFSETs, channels in the listed order, a joint's global transform = the parent's times
// translate(OFFSET) times the channel rotations) computes every joint of every frame from
// the written file; they must be the skeleton's joint centres (virtual subject, full body
// with the head, tasks A and walking). Blender, the real client, is checked in
// pvpython.test_bvh_blender.
#include "imu/body/BVH.h"
#include "imu/body/Skeleton.h"
#include "imu/sim/VirtualSubject.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace imu;

namespace
{
struct Joint
{
  std::string name;
  int parent = -1;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<std::string> channels;
  bool end = false;
};

struct Bvh
{
  std::vector<Joint> joints;
  std::vector<std::vector<double>> frames;
  double frameTime = 0;
};

Bvh readBvh(const std::string& path)
{
  std::ifstream in(path);
  std::string tok;
  Bvh b;
  std::vector<int> stack;
  int last = -1;
  while (in >> tok)
  {
    if (tok == "ROOT" || tok == "JOINT" || tok == "End")
    {
      Joint j;
      in >> j.name; // "Site" for End Site
      j.end = tok == "End";
      j.parent = stack.empty() ? -1 : stack.back();
      b.joints.push_back(j);
      last = static_cast<int>(b.joints.size()) - 1;
    }
    else if (tok == "{")
    {
      stack.push_back(last);
    }
    else if (tok == "}")
    {
      stack.pop_back();
    }
    else if (tok == "OFFSET")
    {
      in >> b.joints[last].offset.x() >> b.joints[last].offset.y() >> b.joints[last].offset.z();
    }
    else if (tok == "CHANNELS")
    {
      int n = 0;
      in >> n;
      b.joints[last].channels.resize(n);
      for (auto& c : b.joints[last].channels)
      {
        in >> c;
      }
    }
    else if (tok == "MOTION")
    {
      std::string w;
      std::size_t frames = 0;
      in >> w >> frames >> w >> w >> b.frameTime; // Frames: N / Frame Time: dt
      std::size_t nch = 0;
      for (const auto& j : b.joints)
      {
        nch += j.channels.size();
      }
      b.frames.assign(frames, std::vector<double>(nch));
      for (auto& f : b.frames)
      {
        for (auto& v : f)
        {
          in >> v;
        }
      }
      EXPECT_TRUE(in.good() || in.eof());
      break;
    }
  }
  return b;
}

/// Global positions of every joint (end sites named "<parent> end") in frame f.
std::map<std::string, Eigen::Vector3d> forward(const Bvh& b, std::size_t f)
{
  std::vector<Eigen::Affine3d> G(b.joints.size());
  std::map<std::string, Eigen::Vector3d> out;
  std::size_t k = 0;
  for (std::size_t i = 0; i < b.joints.size(); ++i)
  {
    const Joint& j = b.joints[i];
    Eigen::Affine3d local = Eigen::Affine3d::Identity();
    local.translate(j.offset);
    for (const auto& c : j.channels)
    {
      const double v = b.frames[f][k++];
      const double a = v * M_PI / 180.0;
      if (c == "Xposition")
        local.translate(Eigen::Vector3d(v, 0, 0));
      else if (c == "Yposition")
        local.translate(Eigen::Vector3d(0, v, 0));
      else if (c == "Zposition")
        local.translate(Eigen::Vector3d(0, 0, v));
      else if (c == "Xrotation")
        local.rotate(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()));
      else if (c == "Yrotation")
        local.rotate(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()));
      else if (c == "Zrotation")
        local.rotate(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
      else
        ADD_FAILURE() << "channel " << c;
    }
    G[i] = j.parent < 0 ? local : G[static_cast<std::size_t>(j.parent)] * local;
    out[j.end ? b.joints[static_cast<std::size_t>(j.parent)].name + " end" : j.name] =
      G[i].translation();
  }
  return out;
}

/// Where each BVH joint must be: the skeleton's landmark (ENU) as BVH y-up coordinates (cm).
const std::map<std::string, std::string> kLandmarkOf = { { "pelvis", "pelvis" },
  { "thorax", "pelvis" }, { "thigh_left", "hip_left" }, { "shank_left", "knee_left" },
  { "foot_left", "ankle_left" }, { "foot_left end", "toe_left" }, { "thigh_right", "hip_right" },
  { "shank_right", "knee_right" }, { "foot_right", "ankle_right" },
  { "foot_right end", "toe_right" }, { "head", "neck" }, { "head end", "head_top" },
  { "scapula_left", "neck" }, { "upper_arm_left", "shoulder_left" },
  { "forearm_left", "elbow_left" }, { "hand_left", "wrist_left" },
  { "hand_left end", "finger_left" }, { "scapula_right", "neck" },
  { "upper_arm_right", "shoulder_right" }, { "forearm_right", "elbow_right" },
  { "hand_right", "wrist_right" }, { "hand_right end", "finger_right" } };

SignalTable centresOf(sim::Task task, unsigned seed)
{
  sim::Options so;
  so.task = task;
  so.repetitions = 2;
  so.samplingRate = 50.0;
  so.errors.ideal = true;
  so.includeHead = true;
  so.seed = seed;
  const sim::Result r = sim::simulate(so);
  skeleton::Options o;
  o.lengths = sim::resolveLengths(so.body);
  std::vector<std::string> pts;
  for (const auto& s : r.orientation.signals)
  {
    pts.push_back(s.point);
  }
  o.mapping = skeleton::defaultMapping(pts, true);
  o.includeHead = true;
  SignalTable in = r.imu;
  for (const auto& s : r.orientation.signals)
  {
    in.signals.push_back(s);
  }
  return skeleton::Skeleton(o, in).jointCentres();
}
} // namespace

TEST(BVH, EveryJointOfEveryFrameIsTheSkeletonsJointCentre)
{
  for (auto task : { sim::Task::ShoulderAbduction, sim::Task::Walking })
  {
    const SignalTable c = centresOf(task, 7);
    const std::string path =
      (std::filesystem::temp_directory_path() / ("imu_bvh_" + std::to_string(::getpid()) + ".bvh"))
        .string();
    const bvh::WriteReport rep = bvh::write(path, c);
    EXPECT_EQ(rep.frames, c.rows());
    EXPECT_EQ(rep.heldFrames, 0u);
    EXPECT_EQ(rep.joints.size(), 17u);
    const Bvh b = readBvh(path);
    ASSERT_EQ(b.frames.size(), c.rows());
    EXPECT_NEAR(b.frameTime, 1.0 / 50.0, 1e-12);
    double worst = 0.0;
    for (std::size_t f = 0; f < c.rows(); ++f)
    {
      const auto pos = forward(b, f);
      for (const auto& [joint, landmark] : kLandmarkOf)
      {
        const auto it = pos.find(joint);
        ASSERT_NE(it, pos.end()) << joint;
        const Signal* s = c.find(landmark + "_POS");
        ASSERT_TRUE(s) << landmark;
        const Eigen::Vector3d enu(s->at(f, 0), s->at(f, 1), s->at(f, 2));
        const Eigen::Vector3d want(enu.x() * 100, enu.z() * 100, -enu.y() * 100);
        worst = std::max(worst, (it->second - want).norm());
      }
    }
    EXPECT_LT(worst, 1e-6) << "cm";
    // the rest pose (channels zero) is the anatomical pose facing +z: feet below the
    // hips, toes in front of the ankles, the left hip at +x
    const Joint* thigh = nullptr;
    const Joint* foot = nullptr;
    const Joint* toe = nullptr;
    for (std::size_t i = 0; i < b.joints.size(); ++i)
    {
      const Joint& j = b.joints[i];
      thigh = j.name == "thigh_left" ? &j : thigh;
      foot = j.name == "foot_left" ? &j : foot;
      toe = j.end && b.joints[static_cast<std::size_t>(j.parent)].name == "foot_left" ? &j : toe;
    }
    ASSERT_TRUE(thigh && foot && toe);
    EXPECT_GT(thigh->offset.x(), 5.0);
    EXPECT_LT(foot->offset.y(), -30.0);
    EXPECT_GT(toe->offset.z(), 10.0);
    std::filesystem::remove(path);
  }
}

TEST(BVH, ErrorsNameTheFile)
{
  SignalTable c = centresOf(sim::Task::ShoulderAbduction, 3);
  const std::string path = (std::filesystem::temp_directory_path() /
    ("imu_bvh_bad_" + std::to_string(::getpid()) + ".bvh"))
                             .string();
  auto err = [&](const SignalTable& t)
  {
    try
    {
      bvh::write(path, t);
    }
    catch (const imu::Error& e)
    {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  SignalTable uneven = c;
  uneven.time[5] += 0.004;
  EXPECT_NE(err(uneven).find(path + ": BVH needs uniformly sampled frames"), std::string::npos);
  SignalTable moved = c;
  moved.find("knee_left_POS")->at(10, 0) += 0.01;
  EXPECT_NE(err(moved).find("not a rigid figure: the shank_left joint moves"), std::string::npos)
    << err(moved);
  SignalTable noRoot = c;
  noRoot.find("pelvis_ORNT")->type = "MISC";
  EXPECT_NE(err(noRoot).find("no pelvis_ORNT"), std::string::npos);
  // a row with a missing segment repeats the previous frame and is counted
  SignalTable gap = c;
  for (int k = 0; k < 4; ++k)
  {
    gap.find("forearm_left_ORNT")->at(20, k) = NAN;
  }
  const auto rep = bvh::write(path, gap);
  EXPECT_EQ(rep.heldFrames, 1u);
  std::filesystem::remove(path);
}
