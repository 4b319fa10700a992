#!/usr/bin/env bash
# The whole project (Core, VTK modules, plugin) built with a sanitizer and its
# tests run there (Testing/Sanitizers/README.md):
#
#   Scripts/sanitize.sh address [--no-build] [CTEST ARGS...]
#       g++ -fsanitize=address,undefined into build-asan/ (IMU_ASAN_BUILD_DIR);
#       every test: C++ (Core, USB, VTK layer), pvpython and pvbatch tests with
#       the sanitizer runtime preloaded into pvpython/pvbatch, the GUI tests.
#   Scripts/sanitize.sh thread [--no-build] [CTEST ARGS...]
#       g++ -fsanitize=thread into build-tsan/ (IMU_TSAN_BUILD_DIR); the live
#       tests: the C++ ones of the live session, drivers, Trigno, capture
#       writer, streaming and USB, and the pvpython live-station tests.
#
# Extra arguments go to ctest (e.g. -R Trigno). --no-build skips the build
# (re-running tests). Needs the packages of Scripts/setup.sh; never touches build/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="${1:-}"
shift || true
build_it=1
if [ "${1:-}" = "--no-build" ]; then
  build_it=0
  shift
fi
supp="$here/Testing/Sanitizers"

case "$mode" in
  address)
    build="${IMU_ASAN_BUILD_DIR:-$here/build-asan}"
    flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
    runtime="$(gcc -print-file-name=libasan.so):$(gcc -print-file-name=libubsan.so)"
    ;;
  thread)
    build="${IMU_TSAN_BUILD_DIR:-$here/build-tsan}"
    flags="-fsanitize=thread -fno-omit-frame-pointer"
    runtime="$(gcc -print-file-name=libtsan.so)"
    ;;
  *)
    sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
    ;;
esac
for lib in ${runtime//:/ }; do
  [ -e "$lib" ] || { echo "[sanitize] $lib not found (g++ 12's sanitizer runtimes)" >&2; exit 1; }
done

# pvpython, pvbatch and the GUI tests' python3 are not built with a
# sanitizer: they get its runtime preloaded (it must come first, before the
# instrumented plugin and modules are dlopen()ed). The tests find these
# wrappers through the cache variables Testing/CMakeLists.txt looks them up in.
wrappers="$build/sanitizer-bin"
mkdir -p "$wrappers"
write_wrapper() {
  local name="$1" real="$2" options="$3"
  cat > "$wrappers/$name" <<EOF
#!/bin/sh
# Made by Scripts/sanitize.sh $mode: $real with the sanitizer runtime preloaded
# (once, when a wrapped parent already preloaded it).
case ":\${LD_PRELOAD:-}:" in
  *":$runtime:"*) ;;
  *) export LD_PRELOAD="$runtime\${LD_PRELOAD:+:\$LD_PRELOAD}" ;;
esac
$options
exec "$real" "\$@"
EOF
  chmod +x "$wrappers/$name"
}
if [ "$mode" = address ]; then
  # ParaView, VTK, Qt and Python allocate for the life of the process and
  # free nothing at exit: LeakSanitizer would report thousands of their
  # blocks, so leaks are checked in the C++ tests only (detect_leaks=1 there).
  # odr-violation: VTK's and ParaView's libraries define the same globals
  # (one copy of each is used; not our code).
  py_options='export ASAN_OPTIONS="detect_leaks=0:detect_odr_violation=0:halt_on_error=1:abort_on_error=0:verify_asan_link_order=0:${ASAN_OPTIONS_EXTRA:-}"'
else
  # ignore_noninstrumented_modules: accesses made inside libraries not built
  # with -fsanitize=thread (Python, ParaView, VTK, Qt, OpenMPI/PMIx, glib) are
  # not checked; their own locking (glib's futex mutexes, atomics) is
  # invisible to TSan and would only give false reports. Every access of the
  # project's own instrumented code still is.
  py_options="export TSAN_OPTIONS=\"halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1:report_signal_unsafe=0:suppressions=$supp/tsan-paraview.supp:\${TSAN_OPTIONS_EXTRA:-}\""
fi
write_wrapper pvpython "$(command -v pvpython)" "$py_options"
write_wrapper pvbatch "$(command -v pvbatch)" "$py_options"
if [ "$mode" = address ]; then
  # The GUI tests' python3 starts /usr/bin/paraview itself: the runtime reaches it through python3.
  write_wrapper python3 /usr/bin/python3 "$py_options"
else
  # dash and bash crash (SIGSEGV at start) with libtsan preloaded, and the
  # test runner (Testing/display_retry.py) starts the sh wrappers above: under
  # ThreadSanitizer python3 runs without the runtime (the GUI tests are not
  # part of the thread run), only pvpython and pvbatch get it.
  printf '#!/bin/sh\n# Made by Scripts/sanitize.sh thread: /usr/bin/python3 as it is (see there).\nexec /usr/bin/python3 "$@"\n' \
    > "$wrappers/python3"
  chmod +x "$wrappers/python3"
fi

if [ "$build_it" = 1 ]; then
  if [ ! -f "$build/build.ninja" ]; then
    cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++ \
      -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
      -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags" -DCMAKE_MODULE_LINKER_FLAGS="$flags" \
      -DIMU_PVPYTHON="$wrappers/pvpython" -DIMU_PVBATCH="$wrappers/pvbatch" \
      -DIMU_SYSTEM_PYTHON="$wrappers/python3"
  fi
  # At most two jobs: the machine is shared.
  jobs="$(nproc)"; [ "$jobs" -gt 2 ] && jobs=2
  cmake --build "$build" -j "$jobs"
fi

cd "$build"
source "$here/Scripts/xvfb.sh"
imu_start_xvfb 1280x1024x24

if [ "$mode" = address ]; then
  # C++ tests: leaks checked (LSan suppressions: third-party only, see the file).
  # verify_asan_link_order=0: the USB tests preload umockdev before the runtime.
  export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:verify_asan_link_order=0:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1${ASAN_OPTIONS_EXTRA:+:$ASAN_OPTIONS_EXTRA}"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"
  ctest --output-on-failure -j 2 "$@"
else
  # The C++ tests use libusb, udev, umockdev and glib (not instrumented): see above.
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1${TSAN_OPTIONS_EXTRA:+:$TSAN_OPTIONS_EXTRA}"
  if [ $# -gt 0 ]; then
    ctest --output-on-failure -j 2 "$@"
  else
    # The live tests: threads, sockets, the recorder, the USB driver.
    ctest --output-on-failure -j 2 -R 'Live|Trigno|Streaming|XBusCapture|Usb|usb|base_station|live_incremental'
  fi
fi
