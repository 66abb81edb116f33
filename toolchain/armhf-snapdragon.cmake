# Cross toolchain for the Qualcomm Snapdragon Flight companion board: 32-bit ARMv7-A Linux,
# hard-float ABI (Debian armhf), NEON.
#
# Why -mcpu=cortex-a15 -mfpu=neon-vfpv4: the board's Krait cores are Qualcomm's own ARMv7-A
# design, which GCC has no tuning for. Krait implements VFPv4 (fused multiply-add) and NEON with
# the ARMv7 virtualization/idiv extensions, which is the feature set of the Cortex-A15; it is
# also a wide out-of-order core like the A15, so cortex-a15 is the closest scheduling model.
# neon-vfpv4 enables both the VFPv4 FMA instructions and NEON (cortex-a9's vfpv3/neon would lose
# FMA; cortex-a7 would tune for an in-order core).
#
# Use: cmake --preset armhf   (or -DCMAKE_TOOLCHAIN_FILE=toolchain/armhf-snapdragon.cmake).
# Tests run through qemu-arm with the Debian cross sysroot as the dynamic loader's root.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR armv7l)

set(PAMPC_TARGET_TRIPLE arm-linux-gnueabihf)
set(PAMPC_TARGET_SYSROOT /usr/${PAMPC_TARGET_TRIPLE})

set(CMAKE_C_COMPILER ${PAMPC_TARGET_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${PAMPC_TARGET_TRIPLE}-g++)
set(CMAKE_AR ${PAMPC_TARGET_TRIPLE}-ar CACHE FILEPATH "")
set(CMAKE_NM ${PAMPC_TARGET_TRIPLE}-nm CACHE FILEPATH "")
set(CMAKE_RANLIB ${PAMPC_TARGET_TRIPLE}-ranlib CACHE FILEPATH "")

set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-a15 -mfpu=neon-vfpv4 -mfloat-abi=hard")
set(CMAKE_CXX_FLAGS_INIT "-mcpu=cortex-a15 -mfpu=neon-vfpv4 -mfloat-abi=hard")

set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm -L ${PAMPC_TARGET_SYSROOT})

include(${CMAKE_CURRENT_LIST_DIR}/cross-common.cmake)
