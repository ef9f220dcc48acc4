# Shared by scripts/test, scripts/demo and scripts/screenshot: install what is missing, build, set up ROS.
# Sourced, not run.

GP_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
GP_BUILD="$GP_ROOT/build"

# Debian 12 packages the package needs to build, test and run (ROS 1 from Debian, CGAL, assimp, HDF5, ...).
GP_PACKAGES=(
  build-essential cmake pkg-config
  catkin ros-base-dev ros-message-generation ros-message-runtime python3-roslaunch python3-rostest python3-rosbag
  python3-rostopic python3-rosnode rosout rosbash python3-visualization-msgs python3-diagnostic-msgs python3-geometry-msgs
  ros-std-msgs ros-geometry-msgs ros-visualization-msgs ros-diagnostic-msgs ros-tf2-msgs
  libtf2-ros-dev libtf2-dev librosbag-dev libdiagnostic-updater-dev libnodeletlib-dev libnodeletlib-tools pluginlib-dev
  libclass-loader-dev librcpputils-dev librcutils-dev libconsole-bridge-dev
  libeigen3-dev libcgal-dev libassimp-dev assimp-testmodels libhdf5-dev libyaml-cpp-dev libcli11-dev
  libbullet-dev libgtest-dev googletest python3-numpy python3-h5py python3-matplotlib
  libtorch-dev libopenblas0-pthread libsuitesparse-dev
)
GP_VIEW_PACKAGES=(rviz xvfb imagemagick python3-yaml)

gp_install() {
  local wanted=("$@") missing=()
  for p in "${wanted[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "installing: ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
  fi
}

gp_build() {
  mkdir -p "$GP_BUILD"
  # Debian's python3 (with catkin_pkg), not a pyenv one that may come first on the PATH.
  cmake -S "$GP_ROOT" -B "$GP_BUILD" -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 \
    -DCATKIN_ENABLE_TESTING=ON > "$GP_BUILD/cmake.log" 2>&1 || { cat "$GP_BUILD/cmake.log"; return 1; }
  make -C "$GP_BUILD" --no-print-directory -j"$(nproc)" "$@"
}

gp_ros_env() {
  export PATH="/usr/bin:$PATH"
  export ROS_HOSTNAME=localhost ROS_MASTER_URI=http://localhost:11311
  export ROS_HOME="${ROS_HOME:-$(mktemp -d /tmp/gp_ros_home.XXXXXX)}"
  # ROS's setup scripts read unset variables.
  set +u
  # shellcheck disable=SC1091
  source "$GP_BUILD/devel/setup.bash"
  set -u
}
