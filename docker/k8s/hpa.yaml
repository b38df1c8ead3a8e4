# CPU-bound service: scale on CPU. Sizing (docs/deploy.md): pods for a
# cohort rate = subjects per hour / (per-pod subjects per hour at 70 %).
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: balance-id
  labels: {app.kubernetes.io/name: balance-id}
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: balance-id}
  minReplicas: 3
  maxReplicas: 20
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 70}
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
