# A still split into 8 shards: an Indexed Job whose pod K renders shard K
# (`texl render --shard auto/8` reads K from JOB_COMPLETION_INDEX, which
# Kubernetes sets in each pod of an Indexed Job). Each shard is written
# atomically to /shared/shards/part_K.texlshard, so a retried pod replaces
# its own shard only. To change the shard count, change `completions` and
# the N of auto/N together (tests/cli_cluster.rs checks they agree).
# When the Job is complete (kubectl wait --for=condition=complete
# job/texl-render-shards), apply merge-job.yaml.
apiVersion: batch/v1
kind: Job
metadata:
  name: texl-render-shards
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16
  template:
    spec:
      restartPolicy: Never
      initContainers:
        # texl writes into an existing directory only.
        - name: prepare
          image: registry.example.com/texl:latest
          command: ["mkdir", "-p", "/shared/shards"]
          volumeMounts:
            - name: shared
              mountPath: /shared
      containers:
        - name: texl
          # An image with the texl binary on PATH (see README "Rendering on a cluster").
          image: registry.example.com/texl:latest
          command: ["texl", "render", "--scene", "/shared/input/scene.toml", "--shard", "auto/8", "--threads", "2", "-o", "/shared/shards/part_%04d.texlshard"]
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
