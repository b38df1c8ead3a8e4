# Server flags as environment variables (every --flag has one:
# --grace-seconds <-> BALANCE_ID_GRACE_SECONDS; `balance-id-server --help`).
apiVersion: v1
kind: ConfigMap
metadata:
  name: balance-id-config
  labels: {app.kubernetes.io/name: balance-id}
data:
  BALANCE_ID_REST_ADDR: "0.0.0.0:8080"
  BALANCE_ID_GRPC_ADDR: "0.0.0.0:50051"
  # Per-pod cache on the pod's emptyDir volume (see deployment.yaml).
  BALANCE_ID_CACHE: "/var/lib/balance-id/balance-id.sqlite"
  BALANCE_ID_CACHE_MAX_MB: "512"
  BALANCE_ID_TOKEN_FILE: "/run/secrets/balance-id/token"
  # Shorter than terminationGracePeriodSeconds (30) minus the preStop pause (5).
  BALANCE_ID_GRACE_SECONDS: "20"
  # One computation per requested core: queueing beyond it is the HPA's cue.
  BALANCE_ID_MAX_CONCURRENT: "2"
