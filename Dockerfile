# A JupyterHub single-user image for a JointLang course: JupyterLab and Notebook 7,
# jupyterhub-singleuser, nbgrader's student extension and JointLang with its kernelspec, every
# version from constraints.txt. It takes the same steps as repo2docker does with binder/ (apt.txt,
# requirements.txt, postBuild), so the two images hold the same set; docs/deploy.md says how to
# build it, run it under a hub, and what was tested.
#
#   docker build -t jointlang-singleuser .
#   # jupyterhub_config.py: c.DockerSpawner.image = "jointlang-singleuser" (or KubeSpawner's image)
#
# The build context keeps .git: the package's version is computed from its tags.

# CPython 3.11 on Debian 12: the interpreter and system constraints.txt was made with (binder/runtime.txt).
FROM python:3.11-slim-bookworm

ARG NB_USER=jovyan
ARG NB_UID=1000
ENV PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PYTHONUNBUFFERED=1

# binder/apt.txt's packages; git for the version from the tags, tini to reap the kernels' children
COPY binder/apt.txt /tmp/apt.txt
RUN apt-get update \
 && sed -e 's/#.*//' /tmp/apt.txt | xargs apt-get install -y --no-install-recommends git tini \
 && rm -rf /var/lib/apt/lists/* /tmp/apt.txt

RUN useradd --create-home --uid "${NB_UID}" --shell /bin/bash "${NB_USER}"

# the sources stay root's: git refuses to read a repository another user owns
COPY . /opt/jointlang
WORKDIR /opt/jointlang
RUN pip install -r binder/requirements.txt \
 && bash binder/postBuild

USER ${NB_USER}
ENV HOME=/home/${NB_USER} \
    SHELL=/bin/bash
WORKDIR /home/${NB_USER}
EXPOSE 8888
ENTRYPOINT ["tini", "-g", "--"]
CMD ["jupyterhub-singleuser"]
