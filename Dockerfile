# jawqc service image: python:3.11-slim + the system libraries Open3D needs at import time.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    JAWQC_DATA_DIR=/data \
    JAWQC_HOST=0.0.0.0 \
    JAWQC_PORT=8000

# Open3D (even headless) loads libGL/libEGL, OpenMP and libusb when imported; poppler-utils
# (pdftotext, pdfinfo) lets an operator check a PDF report's text inside the container.
RUN apt-get update \
 && apt-get install -y --no-install-recommends libgl1 libegl1 libgomp1 libusb-1.0-0 poppler-utils \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /app
# Dependencies first (cached layer), pinned by constraints.txt.
COPY pyproject.toml constraints.txt README.md ./
COPY core ./core
COPY service ./service
COPY samples ./samples
RUN pip install -c constraints.txt .

RUN useradd --system --create-home --uid 10001 jawqc \
 && mkdir -p /data && chown jawqc:jawqc /data
USER jawqc
VOLUME ["/data"]
EXPOSE 8000

HEALTHCHECK --interval=30s --timeout=5s --start-period=30s --retries=3 \
  CMD ["python", "-c", "import urllib.request,sys; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:8000/healthz', timeout=4).status == 200 else 1)"]

ENTRYPOINT ["jawqc"]
CMD ["serve"]
