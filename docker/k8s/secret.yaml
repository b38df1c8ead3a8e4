# Bearer token for both transports. Replace the value before applying:
#   kubectl create secret generic balance-id-token --from-literal=token="$(openssl rand -hex 32)"
apiVersion: v1
kind: Secret
metadata:
  name: balance-id-token
  labels: {app.kubernetes.io/name: balance-id}
type: Opaque
stringData:
  token: "replace-me-with-openssl-rand-hex-32"
