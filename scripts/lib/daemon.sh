# Sourced by demo.sh and view.sh: start fovead on a config in a fresh runtime
# folder, stop it and remove the folder on exit. Sets $runtime and $daemon.
start_daemon() { # CONFIG_TEXT
  runtime=$(mktemp -d /tmp/fovea-XXXXXX)
  printf '%s\n' "$1" > "$runtime/fovead.toml"
  "$bin/fovead" --config "$runtime/fovead.toml" --runtime-dir "$runtime" --quiet &
  daemon=$!
  trap 'kill $daemon 2>/dev/null || true; wait $daemon 2>/dev/null || true; rm -rf "$runtime"' EXIT INT TERM
  for _ in $(seq 100); do
    "$bin/fovea" status --runtime-dir "$runtime" >/dev/null 2>&1 && return 0
    sleep 0.05
  done
  echo "fovead did not start" >&2
  return 1
}
