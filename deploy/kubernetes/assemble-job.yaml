# Joins the 24 frames of render-frames.yaml into an animated GIF, the one
# `texl animate --frames 24` writes on one machine. Apply it once that Job
# is complete:
#   kubectl wait --for=condition=complete --timeout=24h job/texl-render-frames
#   kubectl apply -f deploy/kubernetes/assemble-job.yaml
# A missing frame fails the Job and is named in its log.
apiVersion: batch/v1
kind: Job
metadata:
  name: texl-assemble
spec:
  completions: 1
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: texl
          image: registry.example.com/texl:latest
          command: ["texl", "animate", "--assemble", "/shared/frames", "--frames", "24", "--fps", "12", "-o", "/shared/animation.gif"]
          volumeMounts:
            - name: shared
              mountPath: /shared
      volumes:
        - name: shared
          persistentVolumeClaim:
            claimName: texl-shared
