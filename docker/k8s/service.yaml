# One ClusterIP Service for REST (HTTP/1.1) and gRPC (HTTP/2). A ClusterIP
# balances connections, not calls: a gRPC client keeps its connection on
# one pod. Put an HTTP/2-aware proxy in front (an Ingress with
# backend-protocol GRPC, a mesh) or let gRPC clients balance themselves over
# the headless Service below (dns:///balance-id-headless:50051 with the
# round_robin policy).
apiVersion: v1
kind: Service
metadata:
  name: balance-id
  labels: {app.kubernetes.io/name: balance-id}
spec:
  selector: {app.kubernetes.io/name: balance-id}
  ports:
    - {name: rest, port: 8080, targetPort: rest, protocol: TCP, appProtocol: http}
    - {name: grpc, port: 50051, targetPort: grpc, protocol: TCP, appProtocol: kubernetes.io/h2c}
---
apiVersion: v1
kind: Service
metadata:
  name: balance-id-headless
  labels: {app.kubernetes.io/name: balance-id}
spec:
  clusterIP: None
  selector: {app.kubernetes.io/name: balance-id}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc, protocol: TCP, appProtocol: kubernetes.io/h2c}
