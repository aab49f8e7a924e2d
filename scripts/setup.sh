#!/usr/bin/env bash
# Installs everything wheelchair-vs needs on Debian 12 and builds it into ./.venv. Safe to run twice.
#   apt: ViSP 3.5, OpenCV 4.6, Eigen, GoogleTest, CMake, Ninja, ROS 1 (rospy, rosbag, dynamic_reconfigure for
#        the node's live tuning), ffmpeg,
#        GStreamer 1.22 with its PyGObject bindings (camera pipelines, GStreamerSource), ROS camera_calibration
#        (cameracalibrator.py, tarfile_calibration.py; docs/calibration.md) with the modules it imports but
#        its Debian package does not declare: cv_bridge, image_geometry, OpenCV for /usr/bin/python3.
#   venv: /usr/bin/python3 with system site-packages (so Debian's rospy imports), the package, test tools.
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(libvisp-dev libopencv-dev libeigen3-dev libgtest-dev cmake ninja-build g++ python3-venv python3-dev
  ros-core python3-rospy python3-rosbag python3-geometry-msgs python3-sensor-msgs python3-std-msgs
  python3-diagnostic-msgs python3-nav-msgs python3-genpy python3-dynamic-reconfigure ffmpeg
  python3-gi gir1.2-gstreamer-1.0 gir1.2-gst-plugins-base-1.0 gstreamer1.0-plugins-base gstreamer1.0-plugins-good
  gstreamer1.0-tools
  ros-camera-calibration python3-cv-bridge python3-image-geometry python3-opencv)

missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "[setup] apt-get install ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
  echo "[setup] creating .venv"
  /usr/bin/python3 -m venv --system-site-packages .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q "scikit-build-core>=0.9" "pybind11>=2.12" "numpy>=1.24" pytest hypothesis
# Build once, with the C++ tests on, in a persistent build dir so the tests and the module share one compile.
echo "[setup] building and installing wheelchair-vs (C++ core + Python package)"
.venv/bin/python -m pip install -q --no-build-isolation \
  -Cbuild-dir=build/py -Ccmake.define.WVS_BUILD_TESTS=ON -Ccmake.args=-GNinja ".[test]"
# The peer that eval-perception runs side by side (Lu et al. 2017). --no-deps: it declares opencv-contrib-python,
# whose 5.x would replace the OpenCV 4 wheel pinned beside the core's 4.6 (tests/test_opencv_story.py); it runs on it.
.venv/bin/python -m pip install -q --no-deps "lu-vp-detect==1.0.4"
echo "[setup] ok: $(.venv/bin/wheelchair-vs --version)"
