// SPDX-License-Identifier: BSD-3-Clause
// Reading C3D files (the optical systems' exchange format: Vicon, Qualisys, Motion
// Analysis, BTS, Optotrak, ...). No Debian package reads C3D, so this parser is
// written by hand, after the format's public definition (C3D.org, "The C3D File
// Format User Guide", Motion Lab Systems 2008).
//
// A file is 512-byte blocks: the header (block 1), the parameter section (from the
// block the header's first byte names) and the 3D / analog data (from the block
// POINT:DATA_START, or the header's word 9, names). The parameter section's fourth
// byte names the processor type, which fixes how every number in the file is stored:
//   84 Intel: little-endian integers, IEEE floats;
//   85 DEC:   little-endian integers, VAX F floats (16-bit words swapped, / 4);
//   86 MIPS:  big-endian integers and IEEE floats (SGI, MIPS).
// Parameters are read into groups (POINT, ANALOG, EVENT, TRIAL, ...). Used here:
//   POINT:USED, SCALE (negative: the data are floats), RATE, FRAMES (with
//   TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD for more than 65535 frames), UNITS
//   (mm, cm, m), LABELS and LABELS2.., DESCRIPTIONS; ANALOG:USED, LABELS, UNITS, SCALE,
//   OFFSET, GEN_SCALE, RATE, FORMAT (SIGNED / UNSIGNED); EVENT:USED, CONTEXTS, LABELS,
//   DESCRIPTIONS, TIMES (minutes, seconds); without an EVENT group the header's events.
// Each 3D point per frame is X, Y, Z and a fourth word whose low byte is the residual
// (x |POINT:SCALE|) and whose high byte the cameras; a negative fourth word marks the
// point as not seen in that frame (occluded): NaN here. Analog samples (ANALOG:RATE /
// POINT:RATE per frame) are (value - OFFSET) x SCALE x GEN_SCALE.
//
// Real writers get parts of this wrong; what a reader can repair it does and says so in
// File::notes (C3D.ORG's sample collection, Data/c3d-samples/, is the test set): parameters
// that run past the declared block count (read up to the data start), an entry whose link
// to the next one points outside the section (continued after its description), units
// spelled out or cut ("mete"), POINT:DATA_START 0 (the header's data start), a header
// word 3 holding the channel count (the parameters, if the data section holds them),
// repeated or empty labels (numbered).
// Every byte is untrusted: a truncated file, a parameter running past the end of its
// section, frame counts that disagree, an unknown processor type, a label count that
// disagrees with the point count raise imu::c3d::Error naming the file and what is wrong.
#ifndef imu_C3D_h
#define imu_C3D_h

#include "imu/base/Error.h"
#include "imu/base/SignalTable.h"

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace imu
{
namespace c3d
{

class Error : public imu::Error
{
public:
  /// `where`: what is at fault ("header", "parameter POINT:LABELS", "frame 12", ...).
  Error(const std::string& file, const std::string& where, const std::string& message);
};

enum class Processor : int
{
  Intel = 84,
  DEC = 85,
  MIPS = 86
};

/// One parameter as stored: its type (-1 char, 1 byte, 2 16-bit integer, 4 float),
/// dimensions and values (numbers as double; characters as strings, one per
/// column of a 2-D char array, trailing blanks removed).
struct Parameter
{
  int type = 0;
  std::vector<int> dimensions;
  std::vector<double> numbers;
  std::vector<std::string> strings;
  std::string description;
};

struct Event
{
  std::string context; ///< e.g. "Left", "Right", "General"
  std::string label;   ///< e.g. "Foot Strike"
  std::string description;
  double time = 0.0; ///< s from the start of the recording (frame 1 = 0 s)
};

struct File
{
  Processor processor = Processor::Intel;
  bool floatData = false;          ///< POINT:SCALE < 0
  double pointScale = 1.0;         ///< |POINT:SCALE|
  double pointRate = 0.0;          ///< Hz
  std::size_t firstFrame = 1;      ///< the header's first frame number
  std::size_t frames = 0;          ///< 3D frames read
  std::string pointUnits;          ///< as in the file (e.g. "mm")
  double unitToMetre = 0.001;      ///< factor of pointUnits to m
  std::vector<std::string> labels; ///< one per 3D point
  std::vector<std::string> descriptions;
  /// frames x points x 3 in metres; NaN where the point is not seen
  std::vector<double> points;
  /// frames x points: residual in pointUnits (NaN where not seen)
  std::vector<double> residuals;
  double analogRate = 0.0;        ///< Hz (0 without analog data)
  std::size_t analogPerFrame = 0; ///< analog samples per 3D frame and channel
  std::vector<std::string> analogLabels, analogUnits, analogDescriptions;
  /// (frames x analogPerFrame) x channels, scaled
  std::vector<double> analog;
  std::vector<Event> events;
  std::map<std::string, std::map<std::string, Parameter>> parameters; ///< group -> name
  std::vector<std::string> notes; ///< what was repaired or assumed (duplicate labels, ...)

  double point(std::size_t frame, std::size_t p, int c) const
  {
    return points[(frame * labels.size() + p) * 3 + static_cast<std::size_t>(c)];
  }
  /// The parameter group:name, or nullptr.
  const Parameter* find(const std::string& group, const std::string& name) const;
};

/// Reads a whole file; throws imu::c3d::Error.
File read(const std::string& path);
/// The same from bytes (`name` is used in messages).
File parse(const std::vector<unsigned char>& bytes, const std::string& name);

/// The markers as the data contract's table: time (frame - 1) / rate in s, one
/// `<label>_POS` signal (x, y, z in m, NaN where occluded) per point; metadata: the
/// rates, first frame, units, processor, events (C3DEvents "context|label|time;..."), and
/// the PROCESSING group's numbers (subject measures) as "C3D:PROCESSING:<NAME>".
SignalTable markerTable(const File& f);
/// The analog channels at their own rate: time from the first frame, one `<label>_MISC`
/// signal per channel with its units (empty table without analog data).
SignalTable analogTable(const File& f);

} // namespace c3d
} // namespace imu

#endif
