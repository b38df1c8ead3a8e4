# Sourced by run_wrk.sh and run_soak.sh: write_small_identify DIR writes
# DIR/body.json, the small IdentifySystem request of the REST throughput
# figures (1 trial x 200 samples x 1 channel, max_lag 5), and DIR/post.lua,
# the wrk script that POSTs it as JSON.
write_small_identify() {
  local dir=$1
  python3 - "$dir/body.json" <<'PY'
import json, math, sys
x, data = 0.0, []
for t in range(200):
    x = 0.8 * x + math.sin(1.7 * t) * 0.1
    data.append(round(x, 6))
json.dump({"recording": {"channelCount": 1, "samplePeriodS": 0.01,
                         "trials": [{"data": data}]}, "maxLag": 5},
          open(sys.argv[1], "w"))
PY
  cat > "$dir/post.lua" <<LUA
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
local f = io.open("$dir/body.json", "r")
wrk.body = f:read("*a")
f:close()
LUA
}
