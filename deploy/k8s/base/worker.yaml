# Workers: stateless evaluators that register with the coordinator Service and renew a lease.
# Each advertises its pod IP (downward API), so the coordinator dials the pod directly.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: ascent-worker
  labels:
    app.kubernetes.io/name: ascent
    app.kubernetes.io/component: worker
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: ascent
      app.kubernetes.io/component: worker
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: ascent
        app.kubernetes.io/component: worker
    spec:
      automountServiceAccountToken: false
      enableServiceLinks: false
      # On SIGTERM a worker deregisters and finishes the batch in flight; the coordinator's
      # chunk deadline is 120 s by default (--chunk-timeout-s).
      terminationGracePeriodSeconds: 130
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        runAsGroup: 65532
        fsGroup: 65532
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: worker
          image: ascent
          command: ["/usr/local/bin/ascent-worker"]
          args:
            - --listen=0.0.0.0:50061
            - --coordinator=http://ascent-coordinator:50051
            - --advertise=http://$(POD_IP):50061
            - --threads=$(WORKER_THREADS)
          env:
            - name: POD_IP
              valueFrom:
                fieldRef:
                  fieldPath: status.podIP
            # One evaluation thread per CPU of the limit (rounded up).
            - name: WORKER_THREADS
              valueFrom:
                resourceFieldRef:
                  containerName: worker
                  resource: limits.cpu
                  divisor: "1"
            - name: RUST_LOG
              value: info
            # The worker token only (file of the Secret ascent-tokens, mounted below).
            - name: ASCENT_WORKER_TOKEN_FILE
              value: /etc/ascent/tokens/worker-token
          ports:
            - name: grpc
              containerPort: 50061
          readinessProbe:
            grpc:
              port: 50061
              service: ascent.v1.Evaluator
            periodSeconds: 5
          livenessProbe:
            grpc:
              port: 50061
              service: ascent.v1.Evaluator
            initialDelaySeconds: 5
            periodSeconds: 10
            failureThreshold: 3
          resources:
            requests:
              cpu: "2"
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tokens
              mountPath: /etc/ascent/tokens
              readOnly: true
      volumes:
        - name: tokens
          secret:
            secretName: ascent-tokens
            defaultMode: 0440
            items:
              - key: worker-token
                path: worker-token
