# The volume every pod of the render shares: the scene and its files under
# /shared/input, the shards or frames the tasks write, the merged result.
# ReadWriteMany needs a storage class that offers it (NFS, CephFS, EFS,
# Filestore, Azure Files, ...); set storageClassName to yours.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: texl-shared
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 10Gi
