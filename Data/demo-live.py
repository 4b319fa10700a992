# SPDX-License-Identifier: BSD-3-Clause
# ParaView Python state: the IMU Session demo on the live simulated base station (16 sensors
# streaming the virtual subject's shoulder abductions in real time, through the same decoder as
# a real station). Open it with File > Load State (Python state file) or
# `paraview --state=Data/demo-live.py`; the station streams as soon as it is loaded.
from paraview import simple
from imumocap import pipeline, session

if not hasattr(simple, "IMUSkeleton"):
    pipeline.load_plugin(vars(simple))  # pvpython: the plugin from the build tree
station = simple.IMUBaseStation(registrationName="IMU Base Station (simulated)", Driver=0,
                                SimulatedTask=1, WindowLength=10.0)
demo = session.build(station)
