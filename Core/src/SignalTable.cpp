// SPDX-License-Identifier: BSD-3-Clause
#include "imu/SignalTable.h"
