# The coordinator: a single replica (jobs are coordinated by one process), its run directories
# (spec, events, results of every job) on a persistent volume.
apiVersion: v1
kind: Service
metadata:
  name: ascent-coordinator
  labels:
    app.kubernetes.io/name: ascent
    app.kubernetes.io/component: coordinator
spec:
  selector:
    app.kubernetes.io/name: ascent
    app.kubernetes.io/component: coordinator
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      appProtocol: kubernetes.io/h2c
---
# Governing (headless) service of the StatefulSet: stable DNS ascent-coordinator-0.ascent-coordinator-headless.
apiVersion: v1
kind: Service
metadata:
  name: ascent-coordinator-headless
  labels:
    app.kubernetes.io/name: ascent
    app.kubernetes.io/component: coordinator
spec:
  clusterIP: None
  publishNotReadyAddresses: true
  selector:
    app.kubernetes.io/name: ascent
    app.kubernetes.io/component: coordinator
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: ascent-coordinator
  labels:
    app.kubernetes.io/name: ascent
    app.kubernetes.io/component: coordinator
spec:
  serviceName: ascent-coordinator-headless
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: ascent
      app.kubernetes.io/component: coordinator
  template:
    metadata:
      labels:
        app.kubernetes.io/name: ascent
        app.kubernetes.io/component: coordinator
    spec:
      automountServiceAccountToken: false
      enableServiceLinks: false
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        runAsGroup: 65532
        fsGroup: 65532
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: coordinator
          image: ascent
          command: ["/usr/local/bin/ascent-coordinator"]
          args:
            - --listen=0.0.0.0:50051
            - --run-dir=/var/lib/ascent/runs
          env:
            - name: RUST_LOG
              value: info
            # Tokens: files of the Secret ascent-tokens (secret.yaml), mounted below.
            - name: ASCENT_CLIENT_TOKEN_FILE
              value: /etc/ascent/tokens/client-token
            - name: ASCENT_WORKER_TOKEN_FILE
              value: /etc/ascent/tokens/worker-token
          ports:
            - name: grpc
              containerPort: 50051
          readinessProbe:
            grpc:
              port: 50051
              service: ascent.v1.Coordinator
            periodSeconds: 5
          livenessProbe:
            grpc:
              port: 50051
              service: ascent.v1.Coordinator
            initialDelaySeconds: 5
            periodSeconds: 10
            failureThreshold: 3
          resources:
            requests:
              cpu: 500m
              memory: 512Mi
            limits:
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: runs
              mountPath: /var/lib/ascent
            - name: tokens
              mountPath: /etc/ascent/tokens
              readOnly: true
      volumes:
        - name: tokens
          secret:
            secretName: ascent-tokens
            defaultMode: 0440
            items:
              - key: client-token
                path: client-token
              - key: worker-token
                path: worker-token
  volumeClaimTemplates:
    - metadata:
        name: runs
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 10Gi
