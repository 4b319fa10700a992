// SPDX-License-Identifier: BSD-3-Clause
// Which sensor sits on which tracked point, for the readers of other systems' files (Xsens
// MT Manager, APDM): a text file of `id=point` lines ('#' comments; a leading '_' of the id
// is dropped, as OpenSense writes them), or OpenSense's reader settings XML
// (XsensDataReaderSettings / APDMDataReaderSettings: ExperimentalSensor name="_<id>" with
// name_in_model). The points are the project's tracked points (imu::trackedPointNames, with
// the head) or names canonicalTrackedPoint turns into one (OpenSense's pelvis_imu,
// femur_r_imu, ...).
#ifndef imu_SensorMapping_h
#define imu_SensorMapping_h

#include <cstddef>
#include <map>
#include <string>

namespace imu
{
namespace io
{

/// Sensor ids to tracked points, and where each entry was written (for the errors).
struct SensorMapping
{
  std::string source;                        ///< the mapping file ("" when built in code)
  std::map<std::string, std::string> points; ///< sensor id -> tracked point
  std::map<std::string, std::size_t> lines;  ///< sensor id -> line in `source`
};

/// Reads a mapping file. Throws imu::Error naming the file and line of an entry it cannot
/// use: not `id=point`, an unknown tracked point, an id or a point given twice.
SensorMapping readSensorMapping(const std::string& path);

} // namespace io
} // namespace imu

#endif
