# An animation of 24 frames: an Indexed Job whose pod K renders frame K of
# 24 (`texl animate --frames auto/24`, K from JOB_COMPLETION_INDEX) at time
# K / fps into /shared/frames/frame_K.png. `completions` and the N of
# auto/N must agree (tests/cli_cluster.rs checks it). When the Job is
# complete, apply assemble-job.yaml.
apiVersion: batch/v1
kind: Job
metadata:
  name: texl-render-frames
spec:
  completionMode: Indexed
  completions: 24
  parallelism: 8
  backoffLimit: 48
  template:
    spec:
      restartPolicy: Never
      initContainers:
        # texl writes into an existing directory only.
        - name: prepare
          image: registry.example.com/texl:latest
          command: ["mkdir", "-p", "/shared/frames"]
          volumeMounts:
            - name: shared
              mountPath: /shared
      containers:
        - name: texl
          image: registry.example.com/texl:latest
          command: ["texl", "animate", "/shared/input/flame.texl", "--fps", "12", "--frames", "auto/24", "--threads", "2", "-o", "/shared/frames/frame_%04d.png"]
          resources:
            requests:
              cpu: "2"
          volumeMounts:
            - name: shared
              mountPath: /shared
      volumes:
        - name: shared
          persistentVolumeClaim:
            claimName: texl-shared
