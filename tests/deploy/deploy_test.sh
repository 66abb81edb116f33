#!/usr/bin/env bash
# deploy_test.sh CASE DEPLOY_SCRIPT
# Fake adb / ssh / scp come first on PATH: each records that it was called. A dry run must
# leave no record; its printed commands are compared line by line with the expected ones.
set -euo pipefail
case_name="$1"
deploy="$2"
root="$(cd "$(dirname "${deploy}")/.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "${work}"' EXIT
mkdir -p "${work}/fakebin"
for tool in adb ssh scp; do
  printf '#!/bin/sh\necho "%s $*" >> "%s/called"\n' "${tool}" "${work}" > "${work}/fakebin/${tool}"
  chmod +x "${work}/fakebin/${tool}"
done
export PATH="${work}/fakebin:${PATH}"
binary="${work}/pampc-board"
printf 'not really an ARM binary\n' > "${binary}"
params="${work}/pampc.conf"
printf 'Q_pos_z = 500\n' > "${params}"

fails=0
check() {  # description, condition...
  local what="$1"; shift
  if "$@"; then echo "ok: ${what}"; else echo "FAIL: ${what}"; fails=$((fails + 1)); fi
}
expect_output() {  # expected-file actual-file
  if diff -u "$1" "$2"; then return 0; fi
  return 1
}
nothing_ran() { [[ ! -e "${work}/called" ]]; }

case "${case_name}" in
  SshDryRunPrintsEveryCommandAndRunsNone)
    "${deploy}" --dry-run --via ssh --target pilot@10.0.0.7 --port 2222 --binary "${binary}" \
      --params "${params}" --restart > "${work}/out" 2> "${work}/err"
    cat > "${work}/expected" <<EXP
ssh -p 2222 pilot@10.0.0.7 'mkdir -p /opt/pampc/bin /opt/pampc/etc'
scp -q -P 2222 ${binary} pilot@10.0.0.7:/opt/pampc/bin/pampc-board.new
ssh -p 2222 pilot@10.0.0.7 'chmod 755 /opt/pampc/bin/pampc-board.new && mv -f /opt/pampc/bin/pampc-board.new /opt/pampc/bin/pampc-board'
scp -q -P 2222 ${params} pilot@10.0.0.7:/opt/pampc/etc/pampc.conf.new
ssh -p 2222 pilot@10.0.0.7 'mv -f /opt/pampc/etc/pampc.conf.new /opt/pampc/etc/pampc.conf'
scp -q -P 2222 ${root}/toolchain/board/pampc.service pilot@10.0.0.7:/etc/systemd/system/pampc.service
ssh -p 2222 pilot@10.0.0.7 'systemctl daemon-reload && systemctl enable pampc.service'
ssh -p 2222 pilot@10.0.0.7 'systemctl restart pampc.service'
EXP
    check "printed commands are the ssh deployment" expect_output "${work}/expected" "${work}/out"
    check "no transport command was run" nothing_ran
    check "says it is a dry run" grep -q "dry run" "${work}/err"
    check "warns that the binary is not ARM" grep -q "not an ARM executable" "${work}/err"
    ;;
  AdbDryRunPrintsEveryCommandAndRunsNone)
    "${deploy}" --dry-run --via adb --target SERIAL42 --binary "${binary}" --params "${params}" \
      --init sysv --prefix /data/pampc > "${work}/out" 2> "${work}/err"
    cat > "${work}/expected" <<EXP
adb -s SERIAL42 wait-for-device
adb -s SERIAL42 shell 'mkdir -p /data/pampc/bin /data/pampc/etc'
adb -s SERIAL42 push ${binary} /data/pampc/bin/pampc-board.new
adb -s SERIAL42 shell 'chmod 755 /data/pampc/bin/pampc-board.new && mv -f /data/pampc/bin/pampc-board.new /data/pampc/bin/pampc-board'
adb -s SERIAL42 push ${params} /data/pampc/etc/pampc.conf.new
adb -s SERIAL42 shell 'mv -f /data/pampc/etc/pampc.conf.new /data/pampc/etc/pampc.conf'
adb -s SERIAL42 push ${root}/toolchain/board/pampc.init /etc/init.d/pampc
adb -s SERIAL42 shell 'chmod 755 /etc/init.d/pampc && update-rc.d pampc defaults'
EXP
    check "printed commands are the adb deployment" expect_output "${work}/expected" "${work}/out"
    check "no transport command was run" nothing_ran
    # Without --dry-run the same call runs the (fake) transport: the dry run is what stops it.
    "${deploy}" --via adb --target SERIAL42 --binary "${binary}" --params "${params}" > /dev/null 2>&1
    check "a real run calls adb" grep -q "^adb -s SERIAL42 push ${binary}" "${work}/called"
    ;;
  DefaultsPushTheStrippedBinaryAndTheBoardParameterFile)
    # Without --binary / --params: the armhf build's stripped binary and toolchain/board/pampc.conf,
    # the same file that pampc-board --params reads and the service passes.
    fake_root="${work}/root"
    mkdir -p "${fake_root}/toolchain/board" "${fake_root}/build-armhf/hal/linux"
    cp "${deploy}" "${fake_root}/toolchain/deploy"
    cp "${root}/toolchain/board/pampc.conf" "${root}/toolchain/board/pampc.service" "${fake_root}/toolchain/board/"
    cp "${binary}" "${fake_root}/build-armhf/hal/linux/pampc-board.stripped"
    "${fake_root}/toolchain/deploy" --dry-run --via ssh --target pilot@board > "${work}/out" 2> "${work}/err"
    check "pushes the stripped armhf binary" \
      grep -qx "scp -q ${fake_root}/build-armhf/hal/linux/pampc-board.stripped pilot@board:/opt/pampc/bin/pampc-board.new" "${work}/out"
    check "pushes toolchain/board/pampc.conf as /opt/pampc/etc/pampc.conf" \
      grep -qx "scp -q ${fake_root}/toolchain/board/pampc.conf pilot@board:/opt/pampc/etc/pampc.conf.new" "${work}/out"
    check "the service starts the binary with that parameter file" \
      grep -q -- "--params /opt/pampc/etc/pampc.conf" "${root}/toolchain/board/pampc.service"
    check "the init script passes the same file" \
      grep -qx "PARAMS=/opt/pampc/etc/pampc.conf" "${root}/toolchain/board/pampc.init"
    check "no transport command was run" nothing_ran
    ;;
  MissingBinaryIsAClearErrorWithNonZeroExit)
    rc=0
    "${deploy}" --dry-run --via ssh --target a@b --binary "${work}/missing" > "${work}/out" 2> "${work}/err" || rc=$?
    check "exit code is non-zero" test "${rc}" -ne 0
    check "error names the missing binary" grep -q "board binary not found: ${work}/missing" "${work}/err"
    check "prints no command" test ! -s "${work}/out"
    check "no transport command was run" nothing_ran
    ;;
  BadArgumentsAreRefused)
    for args in "--via ftp --target a@b" "--via ssh" "--via ssh --target a@b --init upstart" "--bogus"; do
      rc=0
      # shellcheck disable=SC2086
      "${deploy}" --dry-run ${args} --binary "${binary}" > /dev/null 2> "${work}/err" || rc=$?
      check "refuses '${args}' with an error" test "${rc}" -ne 0 -a -s "${work}/err"
    done
    check "no transport command was run" nothing_ran
    ;;
  *) echo "unknown case ${case_name}"; exit 2 ;;
esac
[[ ${fails} -eq 0 ]]
