"""What a firmware engineer does with codegen/generated/: add_subdirectory it from CMake, write
ASMC_LITERAL(1) in a float build, initialise structs by field name, build for an FPU-less
Cortex-M0 with unused sections dropped."""
import shutil
import subprocess

import pytest

from codegen import cbuild
from tests.conftest import require_tool

GEN = cbuild.GENERATED
ROOT = GEN.parents[1]

MAIN = r"""
#ifndef NO_STDIO
#include <stdio.h>
#endif
#include "antislip_smc.h"
#include "antislip_smc_gains.h"

int main(void)
{
    static const asmc_gains gains = ASMC_TUNED_GAINS;
    static const asmc_vehicle vehicle = ASMC_TUNED_VEHICLE;
    static const asmc_real rates[] = ASMC_TUNED_RATES_HZ;  /* every rate the gains were tuned at */
    static const asmc_vehicle mine = {.wheel_radius = ASMC_LITERAL(0.3), .track_width = ASMC_LITERAL(1),
                                      .wheel_speed_limit = ASMC_LITERAL(2.5)};
    const asmc_pose pose = {.x = ASMC_LITERAL(-0.2), .y = ASMC_LITERAL(0.8), .theta = ASMC_LITERAL(0)};
    const asmc_reference ref = {.x = ASMC_LITERAL(0), .y = ASMC_LITERAL(1), .theta = ASMC_LITERAL(0),
                                .v = ASMC_LITERAL(1), .omega = ASMC_LITERAL(-1)};
    asmc_command cmd;
    asmc_wheel_command wheels;
    int code = asmc_control(&gains, &pose, &ref, ASMC_LITERAL(0), &cmd);
    if (code == ASMC_OK)
        code = asmc_wheel_speeds(&vehicle, &cmd, ASMC_LITERAL(0), ASMC_LITERAL(0), &wheels);
    if (mine.track_width != vehicle.track_width || ASMC_LITERAL(3) / ASMC_LITERAL(2) != ASMC_LITERAL(1.5)
        || !(rates[0] > 0))
        return 3;
#ifndef NO_STDIO
    printf("%d %d %.17g %.17g %.17g\n", code, (int)sizeof(asmc_real), (double)cmd.v, (double)cmd.omega,
           (double)rates[0]);
#endif
    return code == ASMC_OK ? 0 : 1;
}
"""


def _reference_command():
    """(v, omega) of the Python reference at the input MAIN uses, with the committed gains."""
    from codegen.gains_header import load_tuned_gains
    from derivations.numeric import control_function

    gains, _ = load_tuned_gains()
    v, w, _ = control_function("exact", "tanh")(-0.2, 0.8, 0.0, 0.0, 1.0, 0.0, 1.0, -1.0, 0.0, *gains.as_tuple())
    return float(v), float(w)


@pytest.mark.parametrize("precision", cbuild.PRECISIONS)
def test_integer_literals_designated_initialisers_and_tuned_macros_build_strictly(tmp_path, precision):
    """-Werror -Wpedantic (-Wdouble-promotion in float): ASMC_LITERAL(1) is an asmc_real constant."""
    require_tool("gcc")
    src = tmp_path / "main.c"
    src.write_text(MAIN)
    exe = cbuild.compile_c([*cbuild.generated_sources(), src], tmp_path / "main", precision)
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
    code, size, v, w, rate = int(out[0]), int(out[1]), *map(float, out[2:])
    assert code == 0 and size == (4 if precision == "single" else 8)
    v_ref, w_ref = _reference_command()
    tol = 1e-4 if precision == "single" else 1e-12
    assert abs(v - v_ref) <= tol * max(1, abs(v_ref)) and abs(w - w_ref) <= tol * max(1, abs(w_ref))
    assert rate > 0


CONSUMER = """cmake_minimum_required(VERSION 3.13)
project(firmware C)
add_subdirectory({gen} antislip_smc)
add_executable(firmware main.c)
target_link_libraries(firmware PRIVATE antislip_smc)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_link_options(firmware PRIVATE -Wl,--gc-sections)
endif()
"""


@pytest.mark.parametrize("single", ["OFF", "ON"])
def test_cmake_firmware_adds_the_generated_folder_as_a_subdirectory(tmp_path, single):
    """The generated CMakeLists.txt: a static library target, ASMC_SINGLE propagated to the user."""
    require_tool("cmake")
    require_tool("gcc")
    project = tmp_path / "firmware"
    project.mkdir()
    (project / "main.c").write_text(MAIN)
    (project / "CMakeLists.txt").write_text(CONSUMER.format(gen=GEN.as_posix()))
    build = tmp_path / "build"
    for cmd in (["cmake", "-S", str(project), "-B", str(build), f"-DASMC_SINGLE={single}",
                 "-DCMAKE_C_FLAGS=-Wall -Wextra -Wpedantic -Werror"],
                ["cmake", "--build", str(build)]):
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (build / "antislip_smc" / "libantislip_smc.a").is_file()
    out = subprocess.run([str(build / "firmware")], capture_output=True, text=True, check=True).stdout.split()
    assert out[:2] == ["0", "4" if single == "ON" else "8"]
    assert not any(p.name.startswith("CMake") for p in GEN.iterdir() if p.name != "CMakeLists.txt")


M0 = ("-mcpu=cortex-m0", "-mthumb", "-mfloat-abi=soft")
GC = ("-ffunction-sections", "-fdata-sections", "-Wl,--gc-sections")


def _arm_size(elf):
    out = subprocess.run(["arm-none-eabi-size", str(elf)], capture_output=True, text=True, check=True).stdout
    text, data, bss = (int(v) for v in out.splitlines()[1].split()[:3])
    return text + data


@pytest.mark.slow  # make verify: the M4F build (test_pil) covers the cross-compile in make test
@pytest.mark.needs_arm
@pytest.mark.parametrize("precision", cbuild.PRECISIONS)
def test_fpu_less_cortex_m0_build_and_section_garbage_collection(tmp_path, precision):
    """Soft-float Cortex-M0 (no FPU): builds warning-free in both precisions; -ffunction-sections
    -fdata-sections -Wl,--gc-sections makes the linked image smaller."""
    require_tool("arm-none-eabi-gcc")
    src = tmp_path / "main.c"
    src.write_text(MAIN)
    flags = [*cbuild.flags(precision), *M0, "-DNO_STDIO", f"-I{GEN}", str(src), *map(str, cbuild.generated_sources()),
             "--specs=nano.specs", "--specs=nosys.specs", "-lm"]
    sizes = {}
    for gc in (False, True):
        elf = tmp_path / f"m0_{int(gc)}.elf"
        proc = subprocess.run([shutil.which("arm-none-eabi-gcc"), *flags, *(GC if gc else ()), "-o", str(elf)],
                              capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        sizes[gc] = _arm_size(elf)
    assert sizes[True] < sizes[False]
    symbols = subprocess.run(["arm-none-eabi-nm", str(tmp_path / "m0_1.elf")], capture_output=True, text=True,
                             check=True).stdout
    soft = "__aeabi_fmul" if precision == "single" else "__aeabi_dmul"
    assert soft in symbols  # the arithmetic is the compiler's soft-float library: no FPU needed
