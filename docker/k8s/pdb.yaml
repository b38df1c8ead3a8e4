# Voluntary disruptions (node drains, upgrades) take one pod at a time.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: balance-id
  labels: {app.kubernetes.io/name: balance-id}
spec:
  maxUnavailable: 1
  selector:
    matchLabels: {app.kubernetes.io/name: balance-id}
