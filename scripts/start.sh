#!/usr/bin/env bash
# npm start: set-up, build, and serve the tool on http://127.0.0.1:PORT with an example mesh loaded.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
PORT=${PORT:-4173}
echo "metricframe: open http://127.0.0.1:$PORT/?mesh=spot   (Ctrl+C stops the server)"
exec npx vite preview --config web/vite.config.js --host 127.0.0.1 --port "$PORT" --strictPort
