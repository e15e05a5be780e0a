#!/usr/bin/env bash
# The screenshots of the working view in docs/ (view-table.png, view-diagrams.png): README's
# Norilsk example in a real terminal (xterm, 24-bit colour, DejaVu Sans Mono) on a virtual X
# screen, driven through tmux, captured with xwd.
#
#   apt-get install xterm xvfb x11-apps netpbm tmux fonts-dejavu-core
#   cargo build --release && docs/screenshots.sh [DATA_DIR]   # default ../shared/data
#
# The view runs inside tmux (status bar off, RGB passed through) so the keys can be sent with
# `tmux send-keys`; xterm shows the tmux session at 160×48 cells.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$PWD/target/release/prismview
data=$(realpath "${1:-../shared/data}")
out=$PWD/docs
work=$(mktemp -d)
display=:77
socket=prismview-shot
cleanup() {
  tmux -L "$socket" kill-server 2>/dev/null || true
  [[ -n ${xterm_pid:-} ]] && kill "$xterm_pid" 2>/dev/null || true
  [[ -n ${xvfb_pid:-} ]] && kill "$xvfb_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

# README's example: the trend fitted to the Barnes & Kunilov rows, the rest as the new set.
cd "$work"
python3 - "$data/Schoneveld2020.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
old = rows[0].index("Reference")
for name, keep in [("historical.csv", True), ("new.csv", False)]:
    with open(name, "w", newline="") as f:
        csv.writer(f).writerows([rows[0]] + [r for r in rows[1:]
                                 if (r[old] == "Barnes and Kunilov, 2000") == keep])
PY
"$bin" fit-pattern historical.csv --out trend.toml 2>/dev/null

Xvfb "$display" -screen 0 1800x1200x24 -nolisten tcp &
xvfb_pid=$!
sleep 1
tmux -L "$socket" -f /dev/null new-session -d -s shot -x 160 -y 48 \
  "COLORTERM=truecolor $bin --pattern trend.toml --samples new.csv --graphics halfblock"
tmux -L "$socket" set -g status off
tmux -L "$socket" set -g default-terminal tmux-256color
tmux -L "$socket" set -as terminal-features ',xterm*:RGB'
DISPLAY=$display xterm -title prismview-shot -geometry 160x48+0+0 -fa 'DejaVu Sans Mono' \
  -fs 10 -bg black -fg grey85 -xrm 'XTerm*directColor: true' \
  -e tmux -L "$socket" attach -t shot &
xterm_pid=$!

keys() { tmux -L "$socket" send-keys -t shot "$@"; sleep "${pause:-4}"; }
shot() {
  DISPLAY=$display xwd -name prismview-shot -silent | xwdtopnm 2>/dev/null | pnmtopng >"$out/$1"
  echo "wrote docs/$1"
}

pause=15 keys ''            # the first picture and the background classification
# The table, sorted by the distance to the trend (farthest outside first), the second row
# selected: its marker is ringed in the picture, its name and ratios in the status line.
keys t
keys '<'
keys Down Down
shot view-table.png
# The base seen from above and the diagrams beside it, the selection marked in both.
keys v
keys d
shot view-diagrams.png
keys q
