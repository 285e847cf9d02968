#!/usr/bin/env bash
# The BROAD sweep of docs/accuracy.md ("BROAD"): configs/broad.toml with one change per row,
# filtered and evaluated on trials 09 and 14; prints one markdown table (inclination RMSE during
# movement, filtered / smoothed, degrees; segments whose smoothing the divergence guard rejected;
# worst rest position error of the smoothed output).
#
#   tools/broad_sweep.sh [BUILD_DIR]      (default build/release; data as tools/eval_datasets.sh)
set -euo pipefail

source "$(dirname "$0")/lib.sh"
tool_setup broad_sweep.sh "${1:-}" broad_omc
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

trials=(09_undisturbed_fast_rotation_with_breaks_B 14_undisturbed_slow_translation_with_breaks_B)
for t in "${trials[@]}"; do "$jt" import broad "$data/broad_omc/$t" -o "$out/${t%%_*}.db" --overwrite -q >/dev/null; done

# The edits: seed_p0 drops the [filter.initial] sigmas (back to the seed's P0); set KEY VALUE
# replaces an existing line; after KEY LINE adds LINE after KEY's line; table TEXT appends.
seed_p0='/^sigma_bias_accel_mps2 = /d; /^sigma_scale_accel = /d'
set_key() { printf 's|^%s = .*|%s = %s|;' "$1" "$1" "$2"; }
after_key() { printf '/^%s = /a %s\n' "$1" "$2"; }
reset_nis() { printf '\n[filter.safeguards]\nvelocity_reset_nis = %s\n' "$1"; }

# row LABEL SED_SCRIPT [APPENDED_TOML]
row() {
  local label="$1" script="$2" extra="${3:-}" cells="" t
  { sed -e "$script" "$repo/configs/broad.toml"; printf '%s' "$extra"; } >"$out/c.toml"
  for t in "${trials[@]}"; do
    t="${t%%_*}"
    "$jt" filter "$out/$t.db" -o "$out/$t.f.db" --config "$out/c.toml" --overwrite -q 2>/dev/null
    cells+="$("$jt" eval "$out/$t.f.db" --json | jq -r '.dataset as $d | $d.metrics.inclination_rmse_deg as $m |
      def r: . * 1000 | round / 1000 | tostring;
      " \($m.filtered | r) / \($m.smoothed | r) | \($d.rejected_segments)/\($d.segments) | \($d.metrics.rest_position_max_m.smoothed * 10 | round / 10 | tostring) |"')"
  done
  echo "| $label |$cells"
}

echo "| configs/broad.toml with | 09 filt. / smooth. (°) | 09 rejected | 09 worst rest pos. (m) | 14 filt. / smooth. (°) | 14 rejected | 14 worst rest pos. (m) |"
echo "|---|---|---|---|---|---|---|"
row "the seed's P0 for b_a, s_a (before)" "$seed_p0"
row "seed's P0, velocity_reset_nis = 100" "$seed_p0" "$(reset_nis 100)"
row "seed's P0, velocity_reset_nis = 16" "$seed_p0" "$(reset_nis 16)"
row "seed's P0, vel_walk_mps_per_sqrts = 0.1" "$seed_p0; $(after_key accel_time_constant_s 'vel_walk_mps_per_sqrts = 0.1')"
row "seed's P0, vel_walk_mps_per_sqrts = 1" "$seed_p0; $(after_key accel_time_constant_s 'vel_walk_mps_per_sqrts = 1.0')"
row "**nothing changed** (σ b_a 0.05 m/s², σ s_a 2e-3)" ""
row "velocity_reset_nis = 100" "" "$(reset_nis 100)"
row "vel_walk_mps_per_sqrts = 0.1" "$(after_key accel_time_constant_s 'vel_walk_mps_per_sqrts = 0.1')"
row "σ s_a 3e-4" "$(set_key sigma_scale_accel '[3e-4, 3e-4, 3e-4]')"
row "σ s_a 3e-3" "$(set_key sigma_scale_accel '[3e-3, 3e-3, 3e-3]')"
row "σ s_a 1e-2" "$(set_key sigma_scale_accel '[1e-2, 1e-2, 1e-2]')"
row "σ b_a 0.2 m/s²" "$(set_key sigma_bias_accel_mps2 '[0.2, 0.2, 0.2]')"
row "random-walk a_g (σ_a 30, τ 0)" "$(set_key accel_walk_mps2_per_sqrts 30.0) $(set_key accel_time_constant_s 0.0)"
