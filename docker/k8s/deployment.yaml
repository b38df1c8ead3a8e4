# balance-id-server pods: gRPC health probes (grpc.health.v1), flags from
# the ConfigMap, token from the Secret, cache on a per-pod emptyDir.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: balance-id
  labels: {app.kubernetes.io/name: balance-id}
spec:
  replicas: 3
  selector:
    matchLabels: {app.kubernetes.io/name: balance-id}
  strategy:
    type: RollingUpdate
    rollingUpdate: {maxUnavailable: 0, maxSurge: 1}
  template:
    metadata:
      labels: {app.kubernetes.io/name: balance-id}
    spec:
      # > BALANCE_ID_GRACE_SECONDS (20) + the preStop pause (5): the server
      # finishes its drain before the kubelet sends SIGKILL.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: balance-id-server
          image: localhost/balance-id:latest
          imagePullPolicy: IfNotPresent
          envFrom:
            - configMapRef: {name: balance-id-config}
          ports:
            - {name: rest, containerPort: 8080, protocol: TCP}
            - {name: grpc, containerPort: 50051, protocol: TCP}
          startupProbe:
            grpc: {port: 50051}
            periodSeconds: 1
            failureThreshold: 30
          readinessProbe:
            # NOT_SERVING as soon as SIGTERM arrives: the pod leaves the
            # Service endpoints while it drains.
            grpc: {port: 50051, service: balance.v1.BalanceService}
            periodSeconds: 5
            failureThreshold: 1
          livenessProbe:
            grpc: {port: 50051}
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          lifecycle:
            # Endpoint removal takes a moment to reach every proxy; keep
            # serving meanwhile, then SIGTERM starts the drain.
            preStop:
              exec: {command: ["/bin/sleep", "5"]}
          resources:
            requests: {cpu: "2", memory: 512Mi}
            limits: {cpu: "2", memory: 1536Mi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: cache, mountPath: /var/lib/balance-id}
            - {name: token, mountPath: /run/secrets/balance-id, readOnly: true}
      volumes:
        - name: cache
          emptyDir: {sizeLimit: 1Gi}
        - name: token
          secret: {secretName: balance-id-token, defaultMode: 0440}
