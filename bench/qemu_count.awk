# Reads qemu's `-d in_asm,exec,nochain` log (bench/a53_qemu_count.sh) and prints, per translated
# block, its guest pc (hex), its executions and the guest instructions they executed.
# An "IN:" block lists the block's guest instructions, one "0x<pc>:" line each; a "Trace" line is
# one execution of the block whose guest pc is the second field of [host/pc/flags/cflags]. A pc
# translated again (after an invalidation) keeps the length of its latest translation.
function close_block() {
  if (inblk && start != "") len[start] = n
  inblk = 0
}
/^IN:/ { close_block(); inblk = 1; start = ""; n = 0; next }
inblk && /^0x[0-9a-f]+:/ {
  if (start == "") { start = $1; sub(/^0x/, "", start); sub(/:$/, "", start) }
  n++
  next
}
inblk { close_block() }
/^Trace/ {
  split($4, f, "/")
  pc = f[2]
  sub(/^0+/, "", pc)
  runs[pc]++
}
END {
  close_block()
  for (pc in runs) {
    if (!(pc in len)) { unmatched += runs[pc]; continue }
    printf "%s %.0f %.0f\n", pc, runs[pc], runs[pc] * len[pc]
  }
  if (unmatched) printf "unmatched %.0f 0\n", unmatched
}
