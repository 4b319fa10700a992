// SPDX-License-Identifier: BSD-3-Clause
// The Motion-BIDS reader under fuzzing (shared by fuzz_bids and
// fuzz_bids_sidecar): writes one recording's files into the scratch folder,
// reads it with imu::bids::readRecording + toSignalTable, and checks what
// imu/io/MotionBIDS.h promises:
//   - bad input raises imu::bids::Error and nothing else (no other exception
//     type, no crash), naming one of the recording's files, a line that
//     exists (or 0) and a column within that line (or 0);
//   - a recording read has rows > 0, every channel exactly `rows` values and
//     `missing` = its NaN count; the table has `rows` times and every signal
//     rows x components values;
//   - write -> read is bit-identical (README: "write -> read is
//     bit-identical (tested, NaN positions included)"): the table read is
//     written to a second dataset and read back, time and every value compared
//     bit for bit (NaN with NaN).
#ifndef imu_BidsHarness_h
#define imu_BidsHarness_h

#include <string>

namespace imu
{
namespace fuzz
{

/// The files of one tracking system; an empty optional part means "no such file".
struct BidsFiles
{
  std::string motion; ///< _motion.tsv
  bool hasChannels = true;
  std::string channels; ///< _channels.tsv next to it
  bool hasSidecar = true;
  std::string sidecar;         ///< _motion.json next to it
  bool hasRootSidecar = false; ///< task-<>_tracksys-<>_motion.json at the dataset root
  std::string rootSidecar;     ///  (with a dataset_description.json there)
  bool hasRootChannels = false;
  std::string rootChannels; ///< task-<>_tracksys-<>_channels.tsv at the root
  /// File name of the motion file (entities); empty: the default
  /// "sub-01_task-walk_tracksys-imu_motion.tsv".
  std::string motionName;
};

/// Writes, reads and checks (see the header comment); fail()s on a broken promise.
void runBids(const BidsFiles& files);

} // namespace fuzz
} // namespace imu

#endif
